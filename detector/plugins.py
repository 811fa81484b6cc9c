"""Detectors from other distributions: the ``shoreline.detectors`` entry-point group.

A researcher's package declares, in its own ``pyproject.toml``::

    [project.entry-points."shoreline.detectors"]
    my-net = "my_package.waterline:detect"      # a callable
    my-two = "my_package.registered"            # or a module that registers itself

The entry point's *name* is the detector's name. What it points to is either

- a callable ``detect(image) -> result`` taking the ``(H, W, 3) uint8`` RGB image,
  where ``result`` is a :class:`~detector.base.Waterline`, any object with a ``y``
  attribute, a dict with a ``"y"`` key, or the ``(W,)`` row array itself (rows at
  ``x = j + 0.5``, NaN or ``None`` where there is no waterline); optional
  ``status``, ``reason`` and ``model`` are kept when present; or
- a module that calls :func:`detector.base.register` for ``name`` on import.

Entry points are loaded lazily: on the first lookup of an unknown name (only the
entry points of that name) or when all methods are listed. A failing entry point
is reported with a warning and skipped; a name that is already registered keeps
the built-in detector. Imports nothing of the project outside :mod:`detector`.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from importlib import metadata
from types import ModuleType
from typing import Any

import numpy as np

from .base import STATUS_NONE, STATUS_OK, Outcome

GROUP = "shoreline.detectors"


@dataclass(frozen=True)
class ExternalParams:
    """External callables take no parameters through the registry."""


def rows_from_result(result: Any, width: int, height: int) -> Outcome:
    """Turn what an external detector returned into an :class:`Outcome`.

    Parameters
    ----------
    result : Waterline, object with ``y``, mapping with ``"y"``, or (W,) array-like
        Rows at ``x = j + 0.5``; NaN or ``None`` where there is no waterline.
    width, height : int
        Size of the image the detector saw.

    Returns
    -------
    Outcome
        ``no_waterline`` when no row is finite.

    Raises
    ------
    ValueError
        Rows of the wrong length, not numbers, or outside ``[0, height]``.
    """
    status, reason, model = None, "", {}
    if isinstance(result, Mapping):
        if "y" not in result:
            raise ValueError("external detector returned a mapping without 'y'")
        y_raw = result["y"]
        status, reason = result.get("status"), str(result.get("reason") or "")
        model = result.get("model") or {}
    elif hasattr(result, "y"):
        y_raw = result.y
        status, reason = getattr(result, "status", None), str(getattr(result, "reason", "") or "")
        model = getattr(result, "model", None) or {}
    else:
        y_raw = result
    try:
        y = np.array([np.nan if v is None else v for v in np.asarray(y_raw, dtype=object).ravel()])
        y = y.astype(np.float64)
        shape = np.shape(y_raw)
    except (TypeError, ValueError):
        raise ValueError("external detector rows are not numbers") from None
    if len(shape) != 1 or y.shape[0] != width:
        raise ValueError(f"external detector returned rows of shape {shape}; expected ({width},)")
    finite = np.isfinite(y)
    if np.any(np.isinf(y)) or np.any((y[finite] < 0) | (y[finite] > height)):
        raise ValueError(f"external detector returned rows outside [0, {height}]")
    if not finite.any() or status == STATUS_NONE:
        return Outcome(
            np.full(width, np.nan), STATUS_NONE, reason or "no rows returned", dict(model), {}
        )
    return Outcome(y, STATUS_OK, "", dict(model) if isinstance(model, Mapping) else {}, {})


def _body_of(fn: Callable[[np.ndarray], Any]) -> Callable[[np.ndarray, Any], Outcome]:
    def body(image: np.ndarray, params: ExternalParams) -> Outcome:
        h, w = image.shape[:2]
        return rows_from_result(fn(image), w, h)

    body.__wrapped__ = fn  # where the code lives, for result fingerprints
    return body


def _register_callable(name: str, fn: Callable, summary: str, registry: dict) -> None:
    from .base import MethodSpec

    registry[name] = MethodSpec(name, _body_of(fn), ExternalParams, {}, summary)


def load_entry_points(registry: dict, name: str | None = None) -> list[str]:
    """Load the group's entry points (all, or those called ``name``) into ``registry``.

    Returns the names added. Never raises for a broken plug-in: it warns and goes on.
    """
    added = []
    for ep in metadata.entry_points(group=GROUP):
        if (name is not None and ep.name != name) or ep.name in registry:
            continue
        try:
            obj = ep.load()
        except Exception as err:  # a broken plug-in must not break the built-ins
            warnings.warn(
                f"{GROUP} entry point {ep.name!r} ({ep.value}) failed to load: {err}", stacklevel=2
            )
            continue
        if ep.name in registry:  # a module that registered itself
            added.append(ep.name)
        elif isinstance(obj, ModuleType) or not callable(obj):
            warnings.warn(
                f"{GROUP} entry point {ep.name!r} registered no detector of that name", stacklevel=2
            )
        else:
            _register_callable(ep.name, obj, f"external: {ep.value}", registry)
            added.append(ep.name)
    return added
