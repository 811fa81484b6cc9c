"""``water-edge`` step 5d: an open horizon that the water models cut short.

On open water the far band of the sea, seen at a grazing angle, mirrors the sky and
loses the waves' streaks (they are below a pixel there). Its colour drifts away from
that of the near water the models were seeded with, so they call it "not water", and
the path runs through the sea below it: 7.5-34 px low on 17 of the 61 open-sea renders
of the ``open-water`` and ``backlight`` suites. Nothing stands between sky and sea
there, though: the sky reaches straight down to the horizon, which is the waterline,
and ``line-robust`` finds that line within a pixel or two (0.2-1.4 px on those frames).

The step takes the horizon where four things hold:

1. **The sky ends on a straight line, and has no holes.** The sky of
   :func:`detector.sky.sky_mask` (bright, smooth, connected to the top border, and up
   to orange: eq. (5) up to :data:`OPEN_SKY_MAX_CHROMA`) reaches down in at least
   ``share`` of the columns and ends there within twice ``tol`` of the height of one
   line (least median of residuals, :func:`detector.mirror.lmeds_line`), or runs on
   more than :data:`SKY_RUN_ON_TOLS` tolerances below it (into glitter or a bright far
   band: nothing stands on the horizon there either). A skyline of trees, buildings or
   mountains is not straight; a boat or buoy standing on the horizon takes its own
   columns out of the share. The mask holds :data:`SKY_FILL` of the pixels above its
   end: a pale facade that it takes for sky leaves its windows out.
2. **``line-robust`` agrees.** Its line lies within ``tol`` of the height (at least
   :data:`SKY_EDGE_ROWS`) of the straight line of 1 in the median column, and of the
   sky's end, or the sky runs on below it as above, in ``share`` of the columns (it
   would rather find a far shore's waterline below a straight skyline, or a glitter
   field's edge).
3. **The path is below it**, by more than ``gap`` of the height in the median column;
   or, where the path is at the horizon but for stretches (a calm sea whose far band
   is called "not water" under the sun's glitter or towards one side), in stretches at
   least ``run`` of the width wide in which the sky ends on the line: within twice the
   tolerance, and no more than one tolerance above it, but for gaps of
   :data:`SKY_GAP_FRAC` of the width (here the sky of the stricter bound
   :data:`SKY_MAX_CHROMA`, but in runs of :data:`OPEN_SKY_RUN_FRAC` of the width where
   the looser one ends nearer the line). A
   boat or buoy that stands above the horizon, down to a cabin a few rows high, keeps
   its columns.
4. **What it gives to the water is not darker** than the water under the path (by
   more than ``darker`` L*), as a whole and column by column: far water seen at a
   grazing angle is brighter than near water (+1.4 to +15 L* on the frames the step
   changes), a far flat coast, a breakwater or a low island standing on the horizon is
   not, and neither is the hull of a boat nearer than the horizon whose top is below
   it (the sky reaches down to the line over such a hull, so only its colour tells).

The columns where the path lies more than ``gap`` below the line then take the line's
rows. Where the whole path is below the line, a boat or a buoy nearer than the horizon,
which meets the water below it, is cut at the horizon too unless its hull is darker
than the water (0.2-0.3 px of the median error on the frames it changes): keeping the
columns where the sky ends above the line would keep the boats, but also the columns
towards a low sun, where the sky ends higher.

The share of agreeing columns decides: 0.75-0.98 on the open seas the step changes
(0.75 where boats and an island stand on a fifth of the horizon); on Lake Garda 0.83
and 0.71 on its two open-horizon frames (708_0, 531_0, whose paths are at the horizon
already, so nothing changes) and at most 0.27 on the others; 0.79 on a city river of
``paper-figures`` whose pale facade the sky mask takes for sky down to a straight quay,
where the step would be wrong (18 -> ~48 px): the facade's windows leave holes in that
"sky" (fill 0.38-0.80 on those rivers, 0.96-1.0 under real skies), and the fill test
refuses it whatever the share.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from .base import get_detector
from .intrinsic import log_chromaticity, luma
from .mirror import lmeds_line
from .sky import sky_bottom, sky_mask

#: Rows by which the sky mask may stop short of a sharp horizon (the smallest tolerance).
SKY_EDGE_ROWS = 3.0
#: The sky mask's bound on eq. (5) for the columns of a stretch: ``log 3``, where
#: ``line-robust`` uses ``log 2``. A low sun's sky is yellow near the horizon (0.69-1.04
#: in the band that ``log 2`` leaves out on the open seas at 5-8 deg of sun, a tenth of
#: the height), and daylit foliage (1.0-1.4), which the looser bound may let in, still
#: has to end on a straight line and leave no holes.
SKY_MAX_CHROMA = math.log(3.0)
#: The bound for the tests of the whole frame (does the sky end on a straight line, does
#: ``line-robust`` agree with it): ``log 8``. A sky towards a sun a few degrees high is
#: orange down to the horizon (eq. (5) 1.2-2.0 in its lowest tenth on the backlit open
#: seas at 3-8 deg of sun), and the mask would stop in a dome over the horizon under the
#: sun. Without a bound a far band that mirrors such a sky joins it too (an open sea at
#: 5 deg, 0.8 -> 9.5 px).
OPEN_SKY_MAX_CHROMA = math.log(8.0)
#: Where the two masks' ends differ, the columns of a stretch (condition 3) may follow
#: the :data:`OPEN_SKY_MAX_CHROMA` mask only in runs at least this share of the width wide
#: (an orange sky), and follow the :data:`SKY_MAX_CHROMA` one elsewhere: a beige cabin
#: over the horizon is bright and smooth as well, and would take its boat's columns.
OPEN_SKY_RUN_FRAC = 0.1
#: Tolerances beyond which the sky, where it runs on below the line, counts as agreeing
#: with it: glitter under the sun or a bright far band that the mask takes for sky, with
#: nothing standing on the horizon there. Only for a line within a tolerance of the
#: sky's straight end in the median column, so an edge up in the sky is no horizon.
SKY_RUN_ON_TOLS = 4.0
#: Least share of the pixels above the sky's end that the sky mask holds: a sky has no
#: holes (open seas 0.998-1.0, Garda's cumulus skies 0.96-0.97); a pale facade taken for
#: sky has its windows (city rivers of ``paper-figures`` 0.38-0.80).
SKY_FILL = 0.9
#: The widest gap, as a share of the width, in the columns where the sky reaches the
#: horizon that does not break a stretch (3 columns at 704: the sky's end, a whole row,
#: falls a row short of the tolerance in scattered columns where the line crosses a row).
SKY_GAP_FRAC = 0.004
#: Widest frame that step 5d tests as it is; a wider one is tested on a copy this wide
#: (the sky mask's smoothness is a gradient per pixel: an open sea's far band 1920 px
#: wide is smooth enough to pass for sky, and ``line-robust`` then takes its lower edge).
HORIZON_WORK_WIDTH = 704
#: A copy shorter than this is not made (``line-robust`` finds no line in ~36 rows): a
#: wide, short frame is tested as it is.
MIN_COPY_ROWS = 64
#: The least width, as a share of the frame's, of a stretch that the column-by-column
#: darkness test keeps or refuses (a hull is tens of columns wide).
VETO_FRAC = 0.01


def open_horizon(
    image: np.ndarray,
    y: np.ndarray,
    tol: float,
    share: float,
    gap: float,
    darker: float = 3.0,
    band: float = 0.06,
    run: float = 0.03,
) -> tuple[np.ndarray, int]:
    """Step 5d (module docstring): ``y`` with the horizon where the path runs below it.

    A frame wider than :data:`HORIZON_WORK_WIDTH` is tested on a copy that wide (an area
    resize; not where the copy would be under :data:`MIN_COPY_ROWS` rows), and the
    columns the copy gives to the line take it at full resolution, where the path there
    lies more than ``gap`` below it: ``line-robust``'s line on the full frame where it
    agrees with the copy's within two of the copy's rows in the median column (the finer
    of the two), else the copy's.

    Parameters
    ----------
    image : (H, W, 3) uint8 ndarray
    y : (W,) ndarray
        The water edge's rows, full resolution.
    tol, share, gap : float
        Tolerance of the straight sky end and of ``line-robust``'s agreement with it,
        fractions of ``H``; the share of columns that must agree; how far below the line
        the path must lie, fraction of ``H``.
    darker, band : float
        The rows taken must not be more than ``darker`` L* darker than the ``2 * band * H``
        rows of water under the path, as a whole and column by column (where the whole
        path is below the line, in runs of at least :data:`VETO_FRAC` of the width).
    run : float
        Where the path is at the horizon in the median column, the least width of a
        stretch below it that is taken, fraction of ``W`` (only columns where the sky
        ends within twice the tolerance of the line and no more than one tolerance above
        it, but for gaps of :data:`SKY_GAP_FRAC` of the width).

    Returns
    -------
    rows : (W,) ndarray
        ``y``, or the line in the columns where ``y`` lies more than ``gap * H`` below it.
    n_columns : int
        How many columns took the line (0: the step did not apply).
    """
    height, width = image.shape[:2]
    if y.shape != (width,):
        raise ValueError(f"y must be ({width},), got {y.shape}")
    if width < 16 or share <= 0.0:
        return y, 0
    scale = HORIZON_WORK_WIDTH / width
    small_rows = int(round(height * scale))
    if width <= HORIZON_WORK_WIDTH or small_rows < MIN_COPY_ROWS:
        rows, n, _, _ = _horizon_at(image, y, tol, share, gap, darker, band, run)
        return rows, n
    # a wide frame: the tests on a copy HORIZON_WORK_WIDTH wide, the line in full
    small = cv2.resize(image, (HORIZON_WORK_WIDTH, small_rows), interpolation=cv2.INTER_AREA)
    row_scale = small_rows / height
    y_row = cv2.resize(
        y[None, :].astype(np.float32), (HORIZON_WORK_WIDTH, 1), interpolation=cv2.INTER_AREA
    )
    y_small = y_row[0].astype(np.float64) * row_scale
    _, n, ab, took_small = _horizon_at(small, y_small, tol, share, gap, darker, band, run)
    if n == 0:
        return y, 0
    x = np.arange(width) + 0.5
    line = (ab[0] * scale * x + ab[1]) / row_scale
    # the frame's own line where it agrees with the copy's within two of the copy's rows
    # (it is the finer of the two; the copy's is good to about a row)
    found = get_detector("line-robust")(image)
    if found.status == "ok":
        own = found.model["a"] * x + found.model["b"]
        if np.median(np.abs(own - line)) <= 2.0 / row_scale:
            line = own
    took = took_small[np.minimum((x * scale).astype(np.intp), HORIZON_WORK_WIDTH - 1)]
    below = took & (y - line > gap * height)
    return np.where(below, line, y), int(below.sum())


def _horizon_at(
    image: np.ndarray,
    y: np.ndarray,
    tol: float,
    share: float,
    gap: float,
    darker: float,
    band: float,
    run: float,
) -> tuple[np.ndarray, int, tuple[float, float] | None, np.ndarray | None]:
    """:func:`open_horizon` on the frame as it is.

    Also returns ``line-robust``'s line ``(a, b)`` and the columns that took it (both
    None where none did).
    """
    height, width = image.shape[:2]
    # the sky mask stops up to 2-3 rows above a sharp horizon (its 1 px blur and 3 x 3
    # Sobel), whatever the frame's size: the tolerance is at least that
    tol_rows, gap_rows = max(tol * height, SKY_EDGE_ROWS), gap * height
    band_rows = max(1, int(round(band * height)))
    # the whole frame's tests on a sky mask with a looser colour bound (an orange sky
    # towards a low sun); the columns of a stretch on the stricter one but for wide runs
    # (module constants)
    planes = {"gray": luma(image), "chroma": log_chromaticity(image)}  # for both masks
    sky = sky_mask(image, max_chroma=OPEN_SKY_MAX_CHROMA, **planes)
    bottom = sky_bottom(sky).astype(np.float64)  # 0: no sky in the column
    # cheap tests first: sky in the columns, without holes above its end, the path well
    # below that end, which is straight (on at most 128 columns, and within twice the
    # tolerance: the least-median line is drawn through two columns only)
    if np.mean(bottom > 0) < share or not np.any(y - bottom > gap_rows - tol_rows):
        return y, 0, None, None
    if cv2.countNonZero(sky.view(np.uint8)) < SKY_FILL * bottom.sum():
        return y, 0, None, None
    x = np.arange(width) + 0.5
    some = np.linspace(0, width - 1, min(width, 128)).astype(np.intp)
    a, b = lmeds_line(bottom[some], x=x[some])
    if _share_on_line(bottom, a * x + b, 2.0 * tol_rows, tol_rows) < share:
        return y, 0, None, None
    # the line method, only where the tests got this far; its line in every column (it
    # leaves out the columns where the line runs through what its sky mask holds: a
    # bright band along a sunlit horizon)
    found = get_detector("line-robust")(image)
    if found.status != "ok":
        return y, 0, None, None
    line = found.model["a"] * x + found.model["b"]
    # the sky's straight end is that line (the columns that run on below it count as
    # agreeing only with a line that the others confirm, not with an edge up in the sky)
    if np.median(np.abs(a * x + b - line)) > tol_rows:
        return y, 0, None, None
    if _share_on_line(bottom, line, tol_rows, tol_rows) < share:
        return y, 0, None, None
    below = y - line > gap_rows
    stretches = bool(np.nanmedian(y - line) <= gap_rows)
    least_run = max(1, int(round(run * width)))
    if stretches:
        strict_sky = sky_mask(image, max_chroma=SKY_MAX_CHROMA, **planes)
        bottom = _stretch_sky_end(sky_bottom(strict_sky), bottom, line, tol_rows)
        # the path is at the horizon but for stretches: only where the sky reaches down
        # to the line, in runs at least ``run`` of the width. A boat or buoy nearer than
        # the horizon stands above it and keeps its columns, down to a cabin a few rows
        # high: the sky may end at most ``tol`` above the line (it stops 1-2 rows short
        # of a sharp horizon), but a gap of a few columns a row further up does not break
        # a run (the sky's end is a whole row, the line is not)
        reach = bottom - line
        below &= np.abs(reach) <= 2.0 * tol_rows
        near = reach >= -tol_rows
        gaps = _runs_at_least(~near, max(1, int(round(SKY_GAP_FRAC * width))) + 1)
        below = _runs_at_least(below & ~gaps, least_run)
        if not below.any():
            return y, 0, None, None
    # where the whole path is below the line, a boat nearer than the horizon, which meets
    # the water below it, is cut at the horizon too: where the sky ends above the line, a
    # hull and a low sky that the sky mask calls too yellow (towards a low sun) look the
    # same to this test
    cols = np.flatnonzero(below)
    lightness = _band_lightness(image, line, y, cols, band_rows)
    if _pooled_shortfall(*lightness) > darker:
        return y, 0, None, None
    # and column by column: a hull whose top is below the horizon leaves the sky reaching
    # down to the line there, and is darker than the water under it
    veto = np.zeros_like(below)
    veto[cols] = _column_shortfalls(*lightness) > darker
    if stretches:
        below = _runs_at_least(below & ~veto, least_run)
    else:
        # where the whole path is below the line, in runs at least a hundredth of the
        # width wide, darker or not: a far band close to the threshold would otherwise
        # leave single columns at its lower edge, or single columns lifted off it
        coherent = max(3, int(round(VETO_FRAC * width)))
        below = _runs_at_least(below & ~_runs_at_least(veto, coherent), coherent)
    if not below.any():
        return y, 0, None, None
    ab = (float(found.model["a"]), float(found.model["b"]))
    return np.where(below, line, y), int(below.sum()), ab, below


def _stretch_sky_end(
    strict_end: np.ndarray, open_end: np.ndarray, line: np.ndarray, tol_rows: float
) -> np.ndarray:
    """The sky's end per column for the stretches, ``(W,)``.

    ``strict_end``, the :data:`SKY_MAX_CHROMA` mask's end, but in runs of
    :data:`OPEN_SKY_RUN_FRAC` of the width where it differs from ``open_end`` (the
    :data:`OPEN_SKY_MAX_CHROMA` mask's) by more than ``tol_rows``, whichever of the two
    ends is nearer ``line``: the looser one under an orange sky, the stricter one where
    the looser runs on into warm glitter.
    """
    strict = strict_end.astype(np.float64)
    differs = np.abs(strict - open_end) > tol_rows
    wide = _runs_at_least(differs, max(1, int(round(OPEN_SKY_RUN_FRAC * strict.size))))
    nearer = np.abs(open_end - line) < np.abs(strict - line)
    return np.where(wide & nearer, open_end, strict)


def _share_on_line(bottom: np.ndarray, line: np.ndarray, within: float, tol_rows: float) -> float:
    """Share of the columns whose sky ends within ``within`` rows of ``line``, or runs on
    more than :data:`SKY_RUN_ON_TOLS` times ``tol_rows`` below it (``bottom``: the row
    below each column's lowest sky pixel, 0 where it has none).

    Examples
    --------
    >>> bottom = np.array([50.0, 51.0, 80.0, 40.0, 0.0])
    >>> float(_share_on_line(bottom, np.full(5, 50.0), 3.0, 3.0))
    0.6
    """
    off = bottom - line
    on = (np.abs(off) <= within) | ((bottom > 0) & (off > SKY_RUN_ON_TOLS * tol_rows))
    return float(np.mean(on))


def _band_lightness(
    image: np.ndarray, line: np.ndarray, y: np.ndarray, cols: np.ndarray, band_rows: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """L* of the rows around the path in columns ``cols``, and two masks of them.

    Returns ``(lightness, taken, water)``, each ``(rows, len(cols))``: the rows from the
    line down to the path, and the ``2 * band_rows`` rows under the path (a row left
    out next to it).
    """
    height = image.shape[0]
    top = int(np.clip(np.floor(line[cols].min()), 0, height - 1))
    bottom = int(np.clip(np.ceil(y[cols].max()) + 1 + 2 * band_rows, top + 1, height))
    rows = image[top:bottom, cols].astype(np.float32) / 255.0
    lightness = cv2.cvtColor(rows, cv2.COLOR_RGB2Lab)[..., 0]
    r = np.arange(top, bottom)[:, None]
    taken = (r >= line[cols][None, :]) & (r < y[cols][None, :])
    water = (r >= y[cols][None, :] + 1) & (r < y[cols][None, :] + 1 + 2 * band_rows)
    return lightness, taken, water


def _pooled_shortfall(lightness: np.ndarray, taken: np.ndarray, water: np.ndarray) -> float:
    """How much darker (L*) the taken rows are than the water, medians over all columns.

    The arrays are :func:`_band_lightness`'s; 0 where either mask is empty.
    """
    if not taken.any() or not water.any():
        return 0.0
    return float(np.median(lightness[water]) - np.median(lightness[taken]))


def _column_shortfalls(lightness: np.ndarray, taken: np.ndarray, water: np.ndarray) -> np.ndarray:
    """:func:`_pooled_shortfall` per column, ``(len(cols),)``; -inf where a mask is empty."""
    out = np.full(lightness.shape[1], -np.inf)
    for k in range(lightness.shape[1]):
        if taken[:, k].any() and water[:, k].any():
            column = lightness[:, k]
            out[k] = np.median(column[water[:, k]]) - np.median(column[taken[:, k]])
    return out


def _runs_at_least(mask: np.ndarray, n: int) -> np.ndarray:
    """``mask`` without its runs of ``True`` shorter than ``n`` (1-D).

    Examples
    --------
    >>> _runs_at_least(np.array([1, 1, 0, 1, 1, 1, 0, 1], bool), 3).astype(int).tolist()
    [0, 0, 0, 1, 1, 1, 0, 0]
    """
    out = np.zeros_like(mask)
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    for start, stop in zip(edges[::2], edges[1::2], strict=True):
        if stop - start >= n:
            out[start:stop] = True
    return out
