"""Loaders for the real multiview data shipped in the repository's ``data/`` (pure numpy).

Two datasets, both from the Oxford VGG multi-view data (provenance, licence notes and counts in
``data/README.md``), returned in the layout of :func:`globalopt.triangulatePoints`:

* :func:`load_dinosaur` — the 36-view turntable "Dinosaur": 4983 tracks, or with
  ``subset="324"`` the 324 tracks of ≥ 7 views (the count of Kahl et al.'s set, not verified to be
  their list). VGG gives no 3D points; ``points3d_reference`` is the derived DLT + Gauss–Newton
  L2 triangulation stored with the data (``points3d_triangulated_L2.txt``).
* :func:`load_corridor` — the 11-view "Corridor" (VGG's "Basement sequence"): 737 points, with
  VGG's own reconstruction ``bt.p3d`` as ``points3d_reference``.

Pixel coordinates are the files' own (origin at the top-left, y down); cameras are 3×4 with
x ~ P [X; 1] and P[2]·[X; 1] > 0 for every observation (both sets use a mirrored frame,
det P[:, :3] < 0, so cheirality is the sign of the depth, not of det).

Where the data is found: ``$GLOBALOPT_DATA`` if set, else the first ``data/`` holding
``oxford_dinosaur`` in a directory above this file (the source tree ``python/globalopt/`` and
the build tree ``build/python/globalopt/`` both sit inside the repository), else above the
current directory. An installed wheel carries no data: set ``GLOBALOPT_DATA``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional

import numpy as np

__all__ = ["Dataset", "data_dir", "load_dinosaur", "load_corridor", "reprojection_errors"]

_MARKER = Path("oxford_dinosaur")
DINOSAUR_DIR = "oxford_dinosaur"
CORRIDOR_DIR = "oxford_vgg_multiview/corridor"


@dataclass(frozen=True)
class Dataset:
    """One triangulation problem set: cameras, observations of M points, a reference solution."""

    name: str
    Ps: List[np.ndarray]  # one 3×4 float64 camera per view
    points2d: List[np.ndarray]  # one 2×M float64 per view, NaN where the point is not seen
    track_ids: np.ndarray  # (M,) int64: the point's row in the source files (0-based)
    points3d_reference: Optional[np.ndarray]  # 3×M float64, or None

    @property
    def n_views(self) -> int:
        return len(self.Ps)

    @property
    def n_points(self) -> int:
        return int(self.track_ids.size)

    def visibility(self) -> np.ndarray:
        """(n_views, M) bool: True where the point is observed."""
        return np.stack([np.isfinite(x[0]) for x in self.points2d])

    def n_observations(self) -> int:
        return int(self.visibility().sum())


def data_dir() -> Path:
    """The directory holding the datasets (``$GLOBALOPT_DATA`` overrides the search)."""
    env = os.environ.get("GLOBALOPT_DATA")
    if env:
        d = Path(env).expanduser()
        if not (d / _MARKER).is_dir():
            raise FileNotFoundError(f"GLOBALOPT_DATA={env} has no {_MARKER}/ directory")
        return d
    for start in (Path(__file__).resolve().parent, Path.cwd().resolve()):
        for d in (start, *start.parents):
            if (d / "data" / _MARKER).is_dir():
                return d / "data"
    raise FileNotFoundError(
        "globalopt.datasets: no data/oxford_dinosaur above " f"{Path(__file__).resolve().parent} "
        "or the current directory; set GLOBALOPT_DATA to the repository's data/ directory")


def _read(path: Path, ndmin: int = 2) -> np.ndarray:
    return np.loadtxt(path, comments="#", ndmin=ndmin)


def _stacked_cameras(path: Path) -> List[np.ndarray]:
    a = _read(path)
    if a.shape[1] != 4 or a.shape[0] % 3:
        raise ValueError(f"{path}: expected (3·views)×4 numbers, got {a.shape}")
    return [np.ascontiguousarray(a[3 * k:3 * k + 3]) for k in range(a.shape[0] // 3)]


def _tracks(obs: np.ndarray, n_views: int, n_points: int) -> List[np.ndarray]:
    """`point view x y` rows → one 2×n_points array per view, NaN where unseen."""
    pid, vid = obs[:, 0].astype(np.int64), obs[:, 1].astype(np.int64)
    if pid.min() < 0 or pid.max() >= n_points or vid.min() < 0 or vid.max() >= n_views:
        raise ValueError("observation ids out of range")
    x = np.full((n_views, 2, n_points), np.nan)
    x[vid, :, pid] = obs[:, 2:4]
    return [np.ascontiguousarray(x[k]) for k in range(n_views)]


def load_dinosaur(subset: Optional[str] = None) -> Dataset:
    """The Oxford Dinosaur: 36 views, 4983 tracks (``subset="324"``: the 324-track subset)."""
    d = data_dir() / DINOSAUR_DIR
    Ps = _stacked_cameras(d / "P_stacked.txt")
    ref = _read(d / "points3d_triangulated_L2.txt")  # X Y Z n_views rms max, one row per track
    n = ref.shape[0]
    points2d = _tracks(_read(d / "observations.txt"), len(Ps), n)
    ids = np.arange(n, dtype=np.int64)
    name = "dinosaur"
    if subset is not None:
        if str(subset) != "324":
            raise ValueError(f"subset must be None or '324', got {subset!r}")
        ids = _read(d / "subset324_track_ids.txt", ndmin=1).astype(np.int64)
        points2d = [np.ascontiguousarray(x[:, ids]) for x in points2d]
        name = "dinosaur324"
    return Dataset(name, Ps, points2d, ids, np.ascontiguousarray(ref[ids, :3].T))


def load_corridor() -> Dataset:
    """The Oxford Corridor: 11 views, 737 points, VGG's 3D points as the reference."""
    d = data_dir() / CORRIDOR_DIR / "unified"
    Ps = _stacked_cameras(d / "P_stacked.txt")
    X = _read(d / "points3d.txt")
    points2d = _tracks(_read(d / "observations.txt"), len(Ps), X.shape[0])
    return Dataset("corridor", Ps, points2d, np.arange(X.shape[0], dtype=np.int64),
                   np.ascontiguousarray(X.T))


def reprojection_errors(Ps, points2d, points3d) -> np.ndarray:
    """(n_views, M) distances in pixels between observations and projections, NaN where unseen."""
    X = np.vstack([np.asarray(points3d, dtype=np.float64), np.ones((1, np.shape(points3d)[1]))])
    out = []
    for P, x in zip(Ps, points2d):
        y = np.asarray(P, dtype=np.float64) @ X
        out.append(np.hypot(y[0] / y[2] - x[0], y[1] / y[2] - x[1]))
    return np.stack(out)
