"""Value ranges from the command line, and Cartesian grids of specs.

Range syntax (``--sun-elev``, ``--seed``, ...): comma-separated items, each a
number ``30``, a range ``A..B`` (default step) or ``A..B:STEP``. Ranges
include B when B lies on the grid. ``5..60`` -> 5, 10, ..., 60;
``0.5..2:0.5`` -> 0.5, 1, 1.5, 2; ``5,15,30`` -> 5, 15, 30.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence
from typing import Any

from scenes.spec import SceneSpec, replace_path

MAX_GRID_VALUES = 100_000


class GridError(ValueError):
    """A malformed range or grid; the message says which and why."""


#: Largest magnitude accepted for integer values (seeds): exact in a float.
MAX_INTEGER = 2**53


def _short(text: str, keep: int = 40) -> str:
    """``repr`` of user text, cut to ``keep`` characters so that messages stay one short line."""
    return repr(text if len(text) <= keep else text[: keep - 3] + "...")


def _number(text: str, what: str, integer: bool) -> float:
    text = text.strip()
    try:
        value = float(text)
    except ValueError:
        raise GridError(f"{what}: {_short(text)} is not a number") from None
    if not math.isfinite(value):
        raise GridError(f"{what}: {_short(text)} is not finite")
    if integer and not value.is_integer():
        raise GridError(f"{what}: {_short(text)} is not an integer")
    if integer and abs(value) > MAX_INTEGER:
        raise GridError(f"{what}: {_short(text)} is too large (at most 2^53)")
    return value


def range_count(a: float, b: float, step: float) -> float:
    """Values of ``A..B:STEP`` (``inf`` where the span overflows a float).

    Examples
    --------
    >>> range_count(5, 60, 5)
    12
    >>> range_count(-1e308, 1e308, 1)
    inf
    """
    span = (b - a) / step
    if not math.isfinite(span):
        return math.inf
    return math.floor(span + 1e-9) + 1


def _parse_item(item: str, what: str, default_step: float, integer: bool) -> list[float]:
    if ".." not in item:
        return [_number(item, what, integer)]
    span, _, step_text = item.partition(":")
    parts = span.split("..")
    if "..." in span or len(parts) != 2:
        raise GridError(f"{what}: {_short(item)} is not A, A..B or A..B:STEP")
    a = _number(parts[0], what, integer)
    b = _number(parts[1], what, integer)
    step = _number(step_text, what, integer) if step_text else default_step
    if step <= 0:
        raise GridError(f"{what}: step must be positive in {_short(item)}")
    if b < a:
        raise GridError(f"{what}: range {_short(item)} runs backwards (use A..B with A <= B)")
    n = range_count(a, b, step)
    if n > MAX_GRID_VALUES:
        raise GridError(f"{what}: range {_short(item)} has more than {MAX_GRID_VALUES} values")
    return [round(a + k * step, 10) for k in range(int(n))]


def parse_range(
    text: str, what: str = "value", default_step: float = 5.0, integer: bool = False
) -> list[float]:
    """Parse ``A``, ``A..B``, ``A..B:STEP`` and comma lists into a list, in the order given.

    Examples
    --------
    >>> parse_range("5..20")
    [5.0, 10.0, 15.0, 20.0]
    >>> parse_range("0..3", default_step=1, integer=True)
    [0, 1, 2, 3]
    >>> parse_range("1..2:0.25")
    [1.0, 1.25, 1.5, 1.75, 2.0]
    >>> parse_range("-5..0")
    [-5.0, 0.0]
    """
    if not isinstance(text, str) or not text.strip():
        raise GridError(f"{what}: empty value")
    values: list[float] = []
    for item in text.split(","):
        item = item.strip()
        if not item:
            raise GridError(f"{what}: empty item in {_short(text)}")
        values += _parse_item(item, what, default_step, integer)
        if len(values) > MAX_GRID_VALUES:
            raise GridError(f"{what}: {_short(text)} has more than {MAX_GRID_VALUES} values")
    if integer:
        return [int(v) for v in values]
    return [float(v) + 0.0 for v in values]


def unique(values: Sequence[Any]) -> list[Any]:
    """``values`` without repeats, first occurrence kept (order preserved)."""
    return list(dict.fromkeys(values))


def grid_specs(base: SceneSpec, axes: dict[str, Sequence[Any]]) -> list[SceneSpec]:
    """The Cartesian product of ``axes`` (dotted spec paths -> values) over ``base``.

    The first axis varies slowest. Each spec is validated; a value outside a
    field's range raises :class:`~scenes.validation.SpecError` naming it.
    """
    names = list(axes)
    combos: Iterable[tuple] = itertools.product(*(axes[n] for n in names))
    return [replace_path(base, dict(zip(names, combo))) for combo in combos]
