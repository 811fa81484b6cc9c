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


def _number(text: str, what: str, integer: bool) -> float:
    try:
        value = float(text)
    except ValueError:
        raise GridError(f"{what}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise GridError(f"{what}: {text!r} is not finite")
    if integer and not value.is_integer():
        raise GridError(f"{what}: {text!r} is not an integer")
    return value


def parse_range(
    text: str, what: str = "value", default_step: float = 5.0, integer: bool = False
) -> list[float]:
    """Parse ``A``, ``A..B``, ``A..B:STEP`` and comma lists into a sorted-as-given list.

    Examples
    --------
    >>> parse_range("5..20")
    [5.0, 10.0, 15.0, 20.0]
    >>> parse_range("0..3", default_step=1, integer=True)
    [0, 1, 2, 3]
    >>> parse_range("1..2:0.25")
    [1.0, 1.25, 1.5, 1.75, 2.0]
    """
    if not isinstance(text, str) or not text.strip():
        raise GridError(f"{what}: empty value")
    values: list[float] = []
    for item in text.split(","):
        item = item.strip()
        if not item:
            raise GridError(f"{what}: empty item in {text!r}")
        if ".." in item:
            span, _, step_text = item.partition(":")
            a_text, _, b_text = span.partition("..")
            a = _number(a_text, what, integer)
            b = _number(b_text, what, integer)
            step = _number(step_text, what, integer) if step_text else default_step
            if step <= 0:
                raise GridError(f"{what}: step must be positive in {item!r}")
            if b < a:
                raise GridError(f"{what}: range {item!r} runs backwards (use A..B with A <= B)")
            n = math.floor((b - a) / step + 1e-9)
            if n + 1 > MAX_GRID_VALUES:
                raise GridError(f"{what}: range {item!r} has more than {MAX_GRID_VALUES} values")
            values += [round(a + k * step, 10) for k in range(n + 1)]
        else:
            values.append(_number(item, what, integer))
    if integer:
        return [int(v) for v in values]
    return [float(v) + 0.0 for v in values]


def grid_specs(base: SceneSpec, axes: dict[str, Sequence[Any]]) -> list[SceneSpec]:
    """The Cartesian product of ``axes`` (dotted spec paths -> values) over ``base``.

    The first axis varies slowest. Each spec is validated; a value outside a
    field's range raises :class:`~scenes.validation.SpecError` naming it.
    """
    names = list(axes)
    combos: Iterable[tuple] = itertools.product(*(axes[n] for n in names))
    return [replace_path(base, dict(zip(names, combo))) for combo in combos]
