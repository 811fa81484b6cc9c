"""``load_sample``: one sample folder as a small frozen Python object.

The public entry point for people who want our samples in their own code
(training, plotting, another detector) without learning the file layout of
DESIGN.md, "A sample on disk".
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from scenes.spec import SceneSpec
from scenes.validation import SpecError


class SampleError(ValueError):
    """A sample folder is missing, incomplete or damaged; the message names the file."""


@dataclass(frozen=True)
class Sample:
    """One rendered sample and its ground truth.

    Attributes
    ----------
    path : Path
        The sample folder.
    image : (H, W, 3) uint8 ndarray
        The sensor output detectors see (RGB).
    truth_rows : (W,) float64 ndarray or None
        Waterline row at x = j + 0.5 (corner origin), NaN where none; None
        for a sample rendered without ground truth.
    kind : tuple of W str, or None
        What stands above the water in each column (``terrain``, ``boat``, ...,
        ``horizon``; ``none`` where the column has no waterline).
    labels : (H, W) uint8 ndarray or None
        Semantic class per pixel; ids in ``legend["labels.png"]``.
    labels_mastr : (H, W) uint8 ndarray or None
        0 obstacle/land, 1 water, 2 sky (MaSTr1325/LaRS ids).
    shadow : (H, W) uint8 ndarray or None
        Shadow class per pixel; names in ``legend["shadow.png"]``.
    camera : dict
        ``camera.json``, with ``K`` (3, 3) and ``world_to_camera`` (4, 4,
        OpenCV convention) as float64 arrays.
    spec : SceneSpec
        The full scene specification: re-rendering it reproduces the sample.
    legend : dict
        ``labels.json`` (empty without ground truth).
    """

    path: Path
    image: np.ndarray
    truth_rows: np.ndarray | None
    kind: tuple[str, ...] | None
    labels: np.ndarray | None
    labels_mastr: np.ndarray | None
    shadow: np.ndarray | None
    camera: dict[str, Any]
    spec: SceneSpec
    legend: dict[str, Any] = field(default_factory=dict)

    @property
    def shadow_classes(self) -> dict[str, int]:
        """Shadow class name -> id of ``shadow`` (empty without ground truth)."""
        return dict(self.legend.get("shadow.png", {}))


def _read(path: Path, flags: int) -> np.ndarray:
    if not path.exists():
        raise SampleError(f"sample {path.parent}: {path.name} is missing")
    img = cv2.imread(str(path), flags)
    if img is None:
        raise SampleError(f"sample {path.parent}: {path.name} is not a readable image")
    return img


def _json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise SampleError(f"sample {path.parent}: {path.name} is missing") from None
    except (OSError, json.JSONDecodeError) as err:
        raise SampleError(f"sample {path.parent}: {path.name} is damaged ({err})") from None


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def load_sample(path: str | Path) -> Sample:
    """Load a sample folder written by ``render-scenes`` or ``waterline-sweep``.

    Parameters
    ----------
    path : str or Path
        The sample folder (``DATASET/<sample id>``).

    Returns
    -------
    Sample
        Read-only arrays; truth fields are None for a ``--no-groundtruth`` sample.

    Raises
    ------
    SampleError
        One line naming the folder and the missing or damaged file, or the
        mismatch (an image whose size differs from its camera or truth).

    Examples
    --------
    Render one tiny sample and load it (a few seconds):

    >>> import tempfile
    >>> from pathlib import Path
    >>> from sweeps import load_sample
    >>> from sweeps.render_cli import main as render_scenes
    >>> out = Path(tempfile.mkdtemp())
    >>> render_scenes(["--scene", "lake", "--sun-elev", "20", "--spp", "2", "--quiet",
    ...                "--set", "camera.width_px=88", "--set", "camera.height_px=36",
    ...                "--sun-samples", "4", "--out", str(out)])
    0
    >>> s = load_sample(next(out.glob("lake_*")))
    >>> s.image.shape, s.truth_rows.shape, s.camera["K"].shape, s.spec.sun.elevation_deg
    ((36, 88, 3), (88,), (3, 3), 20.0)
    >>> sorted(s.shadow_classes)[:3]
    ['lit', 'lit_water', 'penumbra']
    >>> import shutil; shutil.rmtree(out)
    """
    folder = Path(path)
    if not folder.is_dir():
        raise SampleError(f"sample {folder}: no such folder")
    image = cv2.cvtColor(_read(folder / "image.png", cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
    h, w = image.shape[:2]
    try:
        spec = SceneSpec.from_json((folder / "spec.json").read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise SampleError(f"sample {folder}: spec.json is missing") from None
    except (OSError, SpecError) as err:
        raise SampleError(f"sample {folder}: spec.json is damaged ({err})") from None
    camera = _json(folder / "camera.json")
    try:
        camera["K"] = _frozen(np.asarray(camera["K"], np.float64).reshape(3, 3))
        camera["world_to_camera"] = _frozen(
            np.asarray(camera["world_to_camera"], np.float64).reshape(4, 4)
        )
    except (KeyError, ValueError, TypeError) as err:
        raise SampleError(f"sample {folder}: camera.json is damaged ({err})") from None
    if (camera.get("width"), camera.get("height")) != (w, h):
        raise SampleError(f"sample {folder}: image.png is {w}x{h} px, camera.json disagrees")
    truth = kind = labels = labels_mastr = shadow = None
    legend: dict[str, Any] = {}
    if (folder / "waterline.json").exists():
        wl = _json(folder / "waterline.json")
        try:
            truth = np.array([np.nan if v is None else float(v) for v in wl["y"]], np.float64)
            kind = tuple("none" if k is None else str(k) for k in wl["kind"])
        except (KeyError, TypeError, ValueError) as err:
            raise SampleError(f"sample {folder}: waterline.json is damaged ({err})") from None
        if truth.shape != (w,) or len(kind) != w:
            raise SampleError(f"sample {folder}: waterline.json does not have {w} columns")
        truth = _frozen(truth)
        labels = _frozen(_read(folder / "labels.png", cv2.IMREAD_UNCHANGED))
        labels_mastr = _frozen(_read(folder / "labels_mastr.png", cv2.IMREAD_UNCHANGED))
        shadow = _frozen(_read(folder / "shadow.png", cv2.IMREAD_UNCHANGED))
        for name, arr in (("labels", labels), ("labels_mastr", labels_mastr), ("shadow", shadow)):
            if arr.shape != (h, w):
                raise SampleError(f"sample {folder}: {name}.png is not {w}x{h} px")
        legend = _json(folder / "labels.json")
    return Sample(
        path=folder,
        image=_frozen(image),
        truth_rows=truth,
        kind=kind,
        labels=labels,
        labels_mastr=labels_mastr,
        shadow=shadow,
        camera=camera,
        spec=spec,
        legend=legend,
    )
