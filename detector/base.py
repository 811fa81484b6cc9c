"""The detector contract: the `Waterline` result, input checks and the method registry.

Every detector sees one ``(H, W, 3) uint8`` RGB image and nothing else, and returns
a :class:`Waterline`. Coordinates are continuous image coordinates (see
``DESIGN.md``): the origin is the top-left corner of the top-left pixel, x to the
right, y down, so the centre of pixel ``(row i, col j)`` is ``(j + 0.5, i + 0.5)``
and the boundary between pixel rows ``i - 1`` and ``i`` is ``y = i``. ``y[j]`` is the
waterline row at ``x = j + 0.5``.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

STATUS_OK = "ok"
STATUS_NONE = "no_waterline"
MIN_SIZE = 16


@dataclass(frozen=True)
class Waterline:
    """What a detector found in one image.

    Attributes
    ----------
    y : (W,) ndarray of float64
        Waterline row at ``x = j + 0.5`` in continuous image coordinates; NaN in
        columns without a waterline (all NaN when ``status`` is ``"no_waterline"``).
    status : str
        ``"ok"`` or ``"no_waterline"``.
    reason : str
        Why nothing was found; empty when ``status`` is ``"ok"``.
    model : dict
        Fitted parameters as JSON-serialisable scalars and lists, e.g. ``{"a": .., "b": ..}``
        for the line ``y = a * x + b``.
    method : str
        Registered name of the method that produced it.
    params : dict
        The method's parameter dataclass as a dict.
    elapsed_s : float
        Wall-clock seconds spent inside the detector.
    diagnostics : dict
        Optional arrays (intrinsic image, background mask, ...); never written to JSON.
    """

    y: np.ndarray
    status: str
    reason: str
    model: dict
    method: str
    params: dict
    elapsed_s: float
    diagnostics: dict = field(default_factory=dict, repr=False)

    @property
    def ok(self) -> bool:
        """True when a waterline was found."""
        return self.status == STATUS_OK

    def to_json_dict(self) -> dict:
        """JSON-ready dict of everything except ``diagnostics`` (NaN rows become ``None``)."""
        return {
            "method": self.method,
            "status": self.status,
            "reason": self.reason,
            "y": [None if not math.isfinite(v) else float(v) for v in self.y.tolist()],
            "model": jsonable(self.model),
            "params": jsonable(self.params),
            "elapsed_s": float(self.elapsed_s),
        }


class Outcome(NamedTuple):
    """What a method body returns; the registry wrapper turns it into a `Waterline`."""

    y: np.ndarray
    status: str
    reason: str
    model: dict
    diagnostics: dict


def found(y: np.ndarray, model: dict, diagnostics: dict) -> Outcome:
    """An ``ok`` outcome with rows ``y`` (NaN outside ``[0, H]`` is the caller's job)."""
    return Outcome(np.asarray(y, dtype=np.float64), STATUS_OK, "", model, diagnostics)


def not_found(width: int, reason: str, model: dict | None = None, diagnostics=None) -> Outcome:
    """A ``no_waterline`` outcome: all-NaN rows and a human-readable reason."""
    return Outcome(np.full(width, np.nan), STATUS_NONE, reason, model or {}, diagnostics or {})


def jsonable(value: Any) -> Any:
    """Convert numpy scalars/arrays, tuples and non-finite floats to plain JSON values."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return [jsonable(v) for v in value.tolist()]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else None
    return value


def rgb_from_decoded(img: np.ndarray) -> np.ndarray:
    """OpenCV's decoded ``(H, W)`` grey, ``(H, W, 3)`` BGR or ``(H, W, 4)`` BGRA as RGB.

    Grey is repeated into the three channels and alpha dropped: how ``detect-waterline``
    and ``waterline-eval`` read their files (each checks the depth and size itself).

    Examples
    --------
    >>> rgb_from_decoded(np.array([[[1, 2, 3, 255]]], np.uint8)).tolist()
    [[[3, 2, 1]]]
    >>> rgb_from_decoded(np.array([[7]], np.uint8)).tolist()
    [[[7, 7, 7]]]
    """
    if img.ndim == 2:
        return np.repeat(img[..., None], 3, axis=2)
    if img.ndim != 3 or img.shape[2] not in (3, 4):
        raise ValueError(f"expected grey, BGR or BGRA, got shape {img.shape}")
    return np.ascontiguousarray(img[..., 2::-1])


def validate_image(image: Any) -> np.ndarray:
    """Check the detector input contract and return the image unchanged.

    Parameters
    ----------
    image : (H, W, 3) ndarray of uint8
        RGB image, ``H, W >= 16``.

    Raises
    ------
    ValueError
        Naming the problem: not an array, wrong dtype, wrong shape or channel count,
        or smaller than 16 x 16.
    """
    if not isinstance(image, np.ndarray):
        raise ValueError(f"image must be a numpy ndarray, got {type(image).__name__}")
    if image.ndim != 3 or image.shape[2] != 3:
        channels = image.shape[2] if image.ndim == 3 else "no"
        raise ValueError(
            f"image must have shape (H, W, 3) RGB, got shape {image.shape} ({channels} channels)"
        )
    if image.dtype != np.uint8:
        raise ValueError(f"image dtype must be uint8, got {image.dtype}")
    h, w = image.shape[:2]
    if h < MIN_SIZE or w < MIN_SIZE:
        raise ValueError(f"image is {w}x{h} pixels; detectors need at least {MIN_SIZE}x{MIN_SIZE}")
    return image


def check_plane(array: Any, name: str = "array") -> np.ndarray:
    """Check that ``array`` is a non-empty 2-D ``(H, W)`` ndarray and return it."""
    if not isinstance(array, np.ndarray) or array.ndim != 2 or array.size == 0:
        shape = getattr(array, "shape", None)
        raise ValueError(f"{name} must be a non-empty (H, W) ndarray, got shape {shape}")
    return array


# ----------------------------------------------------------------------------- registry


@dataclass(frozen=True)
class MethodSpec:
    """One registered detector: its body, parameter class and default overrides."""

    name: str
    body: Callable[[np.ndarray, Any], Outcome]
    params_cls: type
    defaults: Mapping[str, Any]
    summary: str

    def make_params(self, **overrides: Any) -> Any:
        """Build the frozen parameter dataclass; unknown names raise ``ValueError``.

        Without overrides the instance is built once per spec and shared (the dataclasses
        are frozen).
        """
        if not overrides:
            cached = _DEFAULT_PARAMS.get(self.name)
            if cached is not None and cached[0] is self:
                return cached[1]
        fields = dataclasses.fields(self.params_cls)
        names = {f.name for f in fields}
        unknown = sorted(set(overrides) - names)
        if unknown:
            raise ValueError(
                f"unknown parameter(s) for method {self.name!r}: {', '.join(unknown)}; "
                f"known: {', '.join(sorted(names))}"
            )
        switches = {f.name for f in fields if f.type in ("bool", bool)}
        for name in sorted(switches & set(overrides)):
            # a string such as "False" is truthy: refuse it rather than run with the switch on
            if not isinstance(overrides[name], (bool, np.bool_)):
                raise ValueError(
                    f"parameter {name!r} of method {self.name!r} must be a bool (true or "
                    f"false on the command line), got {overrides[name]!r}"
                )
        params = self.params_cls(**{**self.defaults, **overrides})
        if not overrides:
            _DEFAULT_PARAMS[self.name] = (self, params)
        return params

    def __call__(self, image: np.ndarray, **overrides: Any) -> Waterline:
        """Run the detector on ``image`` (see :func:`detector.detect`)."""
        validate_image(image)
        params = self.make_params(**overrides)
        t0 = time.perf_counter()
        out = self.body(image, params)
        elapsed = time.perf_counter() - t0
        return Waterline(
            y=out.y,
            status=out.status,
            reason=out.reason,
            model=jsonable(out.model),
            method=self.name,
            params=params_json(params),
            elapsed_s=elapsed,
            diagnostics=out.diagnostics,
        )


_REGISTRY: dict[str, MethodSpec] = {}
#: name -> (spec, its parameters without overrides), built on first use.
_DEFAULT_PARAMS: dict[str, tuple[MethodSpec, Any]] = {}
#: parameters -> their JSON form (:func:`params_json`); a few dozen sets at most.
_PARAMS_JSON: dict[Any, dict] = {}


def params_json(params: Any) -> dict:
    """``jsonable(dataclasses.asdict(params))``, memoised for hashable (frozen) parameters.

    Each call returns a fresh dict (and fresh lists), so a caller may change it.
    """
    try:
        cached = _PARAMS_JSON.get(params)
    except TypeError:  # not hashable
        return jsonable(dataclasses.asdict(params))
    if cached is None:
        cached = jsonable(dataclasses.asdict(params))
        if len(_PARAMS_JSON) >= 64:
            _PARAMS_JSON.clear()
        _PARAMS_JSON[params] = cached
    return _fresh(cached)


def _fresh(value: Any) -> Any:
    """A copy of the dicts and lists of a JSON value (the scalars are immutable)."""
    if isinstance(value, dict):
        return {k: _fresh(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_fresh(v) for v in value]
    return value


def register(
    name: str, params_cls: type, summary: str, **defaults: Any
) -> Callable[[Callable], Callable]:
    """Decorator: register ``body(image, params) -> Outcome`` under ``name``."""

    def wrap(body: Callable[[np.ndarray, Any], Outcome]) -> Callable:
        if name in _REGISTRY:
            raise ValueError(f"detector {name!r} registered twice")
        _REGISTRY[name] = MethodSpec(name, body, params_cls, dict(defaults), summary)
        return body

    return wrap


def get_detector(name: str) -> MethodSpec:
    """Return the registered detector ``name``; ``ValueError`` listing the known names.

    An unknown name is looked up once in the ``shoreline.detectors`` entry points
    (:mod:`detector.plugins`) before giving up.
    """
    if isinstance(name, str) and name not in _REGISTRY:
        from .plugins import load_entry_points

        load_entry_points(_REGISTRY, name)
    if not isinstance(name, str) or name not in _REGISTRY:
        raise ValueError(f"unknown method {name!r}; available: {', '.join(available_methods())}")
    return _REGISTRY[name]


def available_methods() -> list[str]:
    """Names of all registered detectors (entry points included), in registration order."""
    from .plugins import load_entry_points

    load_entry_points(_REGISTRY)
    return list(_REGISTRY)


# ----------------------------------------------------------------------------- requirements

#: name -> check(params) returning why the detector cannot run (a missing model file), or None.
_REQUIREMENTS: dict[str, Callable[[Any], str | None]] = {}
#: name -> state(params): identity of the data it reads (a model file), for result fingerprints.
_STATES: dict[str, Callable[[Any], str]] = {}


def declare_requirement(
    name: str, unavailable: Callable[[Any], str | None], state: Callable[[Any], str] | None = None
) -> None:
    """Declare what registered detector ``name`` needs besides the image (e.g. a model file).

    ``unavailable(params)`` says in one line why it cannot run (and which command
    fixes it), or returns None; ``state(params)`` identifies the data it reads, so
    that results made with other data are not reused.
    """
    if name not in _REGISTRY:
        raise ValueError(f"detector {name!r} is not registered")
    _REQUIREMENTS[name] = unavailable
    if state is not None:
        _STATES[name] = state


def unavailable_reason(name: str, **overrides: Any) -> str | None:
    """Why detector ``name`` cannot run with these parameters, or None when it can."""
    check = _REQUIREMENTS.get(name)
    return check(get_detector(name).make_params(**overrides)) if check else None


def detector_state(name: str, **overrides: Any) -> str:
    """Identity of the data detector ``name`` reads ('' for pure image methods)."""
    state = _STATES.get(name)
    return state(get_detector(name).make_params(**overrides)) if state else ""


def detector_states() -> dict[str, str]:
    """:func:`detector_state` of every detector that declared one (default parameters)."""
    return {name: detector_state(name) for name in _STATES}


def runnable_methods(names: list[str]) -> list[str]:
    """The names in ``names`` whose detectors can run now (see :func:`unavailable_reason`)."""
    return [n for n in names if unavailable_reason(n) is None]
