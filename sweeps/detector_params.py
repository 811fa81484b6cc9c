"""A sweep axis over detector parameters: ``--detector-param wei2018.eps1=0.1,0.25,0.5``.

Each axis names a registered detector, one of its parameter fields and a list of
values (the range syntax of :mod:`sweeps.grid` for numbers, or comma-separated JSON
values such as ``final`` or ``[0, 150]``). Axes of one detector combine as a
Cartesian product; every combination is run as its own *variant*, labelled
``method[name=value;...]`` with JSON values (``wei2018[eps1=0.1]``), next to the
plain detectors of the sweep. The label is all a worker needs: :func:`split_label`
turns it back into the method and its keyword overrides. In TOML::

    [detector_params]
    "wei2018.eps1" = [0.1, 0.25, 0.5]      # or "0.1..0.5:0.2"
    "wei2018.eps2" = "2,4"
"""

from __future__ import annotations

import itertools
import json
from typing import Any

from sweeps.grid import GridError, parse_range

#: One axis: (method, parameter name, values).
Axis = tuple[str, str, tuple[Any, ...]]


def _value(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def parse_values(text: str, what: str) -> tuple[Any, ...]:
    """Values of one axis, in order.

    ``"0.1..0.5:0.2"`` (a range, step 1 by default) -> numbers, integers when the text
    has no decimal point; otherwise each comma-separated item as JSON (``0.25``, ``100``,
    ``[0, 150]``) or, failing that, as a string (``final``).
    """
    if ".." in text:
        values = parse_range(text, what, default_step=1.0)
        integral = "." not in text.replace("..", "") and "e" not in text.lower()
        return tuple(int(v) if integral and float(v).is_integer() else v for v in values)
    items = [t.strip() for t in _split_top(text)]
    if not items or any(not t for t in items):
        raise GridError(f"{what}: empty value in {text!r}")
    return tuple(_value(t) for t in items)


def _split_top(text: str) -> list[str]:
    """Split on commas outside brackets (so ``[0, 150],[0, 140]`` gives two items)."""
    out, depth, cur = [], 0, ""
    for ch in text:
        depth += ch in "[{"
        depth -= ch in "]}"
        if ch == "," and depth == 0:
            out.append(cur)
            cur = ""
        else:
            cur += ch
    return [*out, cur]


def parse_axis(text: str) -> Axis:
    """``"wei2018.eps1=0.1,0.25"`` -> ``("wei2018", "eps1", (0.1, 0.25))``.

    Raises
    ------
    GridError
        Malformed text (the message names it).
    """
    what = f"--detector-param {text!r}"
    key, sep, values = text.partition("=")
    method, dot, name = key.strip().rpartition(".")
    if not sep or not dot or not method or not name or not values.strip():
        raise GridError(f"{what}: expected METHOD.PARAM=VALUES, e.g. wei2018.eps1=0.1,0.25,0.5")
    return method, name, parse_values(values, what)


def axes_from_mapping(table: dict[str, Any]) -> tuple[Axis, ...]:
    """Axes of a TOML ``[detector_params]`` table (``"method.param" = list or string``)."""
    out = []
    for key, value in table.items():
        if isinstance(value, list) and value:
            out.append(parse_axis(f"{key}=" + ",".join(json.dumps(v) for v in value)))
        elif isinstance(value, (str, int, float)) and not isinstance(value, bool):
            out.append(parse_axis(f"{key}={value}"))
        else:
            raise GridError(f"detector_params.{key}: expected a list or a range string")
    return tuple(out)


def label(method: str, overrides: dict[str, Any]) -> str:
    """``method[name=value;...]`` with JSON values in the given order."""
    inner = ";".join(f"{k}={json.dumps(v)}" for k, v in overrides.items())
    return f"{method}[{inner}]"


def split_label(text: str) -> tuple[str, dict[str, Any]]:
    """Inverse of :func:`label`; a plain name gives ``(name, {})``."""
    if not text.endswith("]") or "[" not in text:
        return text, {}
    method, _, inner = text[:-1].partition("[")
    overrides = {}
    for part in inner.split(";"):
        k, _, v = part.partition("=")
        overrides[k] = json.loads(v)
    return method, overrides


def variants(axes: tuple[Axis, ...], available: list[str]) -> list[str]:
    """Labels of every variant, validated against the registry (one product per method).

    Raises
    ------
    GridError
        Unknown method or parameter, a value the method refuses, or an axis given twice.
    """
    from detector import get_detector

    by_method: dict[str, dict[str, tuple[Any, ...]]] = {}
    for method, name, values in axes:
        if method not in available:
            raise GridError(
                f"--detector-param: unknown method {method!r} (known: {', '.join(available)})"
            )
        if name in by_method.setdefault(method, {}):
            raise GridError(f"--detector-param: {method}.{name} given twice")
        by_method[method][name] = values
    out = []
    for method, params in by_method.items():
        spec = get_detector(method)
        for combo in itertools.product(*params.values()):
            overrides = dict(zip(params, combo, strict=True))
            try:
                spec.make_params(**overrides)
            except (ValueError, TypeError) as err:
                raise GridError(f"--detector-param {label(method, overrides)}: {err}") from None
            out.append(label(method, overrides))
    return out


def describe(overrides: dict[str, Any]) -> str:
    """``"eps1=0.1;eps2=4"`` for the results table (empty for a plain detector)."""
    return ";".join(f"{k}={json.dumps(v)}" for k, v in overrides.items())
