"""The real datasets: globalopt.datasets when the package has it, else a private loader of the same
files (data/ in the project, or ../shared/data), so the real-data tests do not depend on it."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

_HERE = Path(__file__).resolve()
_CANDIDATES = [_HERE.parents[2] / "data", Path("/work/shared/data")]


@dataclass
class _Dataset:
    name: str
    Ps: list
    points2d: list
    track_ids: np.ndarray
    points3d_reference: np.ndarray


def _dir():
    for d in _CANDIDATES:
        if (d / "oxford_dinosaur" / "observations.txt").is_file():
            return d
    raise FileNotFoundError("no data directory among %s" % _CANDIDATES)


def _load(sub, n_points, name, points_file, points_cols=3):
    d = _dir() / sub
    Pst = np.loadtxt(d / "P_stacked.txt")
    Ps = [Pst[3 * k:3 * k + 3].copy() for k in range(Pst.shape[0] // 3)]
    obs = np.loadtxt(d / "observations.txt", comments="#")
    pts = [np.full((2, n_points), np.nan) for _ in Ps]
    for pid, vid, x, y in obs:
        pts[int(vid)][:, int(pid)] = (x, y)
    X = np.loadtxt(d / points_file)[:, :points_cols].T.copy()
    return _Dataset(name, Ps, pts, np.arange(n_points), X)


def _private_dinosaur(subset=None):
    ds = _load("oxford_dinosaur", 4983, "dinosaur", "points3d_triangulated_L2.txt")
    if subset is None:
        return ds
    ids = np.loadtxt(_dir() / "oxford_dinosaur" / "subset324_track_ids.txt", dtype=int, comments="#")
    return _Dataset("dinosaur324", ds.Ps, [x[:, ids] for x in ds.points2d], ids, ds.points3d_reference[:, ids])


def _private_corridor():
    return _load("oxford_vgg_multiview/corridor/unified", 737, "corridor", "points3d.txt")


def load_dinosaur(subset=None):
    try:
        from globalopt import datasets
        return datasets.load_dinosaur(subset)
    except ImportError:
        return _private_dinosaur(subset)


def load_corridor():
    try:
        from globalopt import datasets
        return datasets.load_corridor()
    except ImportError:
        return _private_corridor()
