"""globalopt.datasets: the shipped data loads with the counts and reprojection errors of data/README.md."""

import numpy as np
import pytest

from globalopt import datasets as D  # the build tree's copy: scripts/test builds first


def _errors(ds):
    e = D.reprojection_errors(ds.Ps, ds.points2d, ds.points3d_reference)
    assert np.array_equal(np.isfinite(e), ds.visibility())  # every observation, nothing else
    return e[np.isfinite(e)]


def _check_layout(ds, views, points):
    assert ds.n_views == len(ds.points2d) == views and ds.n_points == points
    for P, x in zip(ds.Ps, ds.points2d):
        assert P.shape == (3, 4) and P.dtype == np.float64 and np.all(np.isfinite(P))
        assert x.shape == (2, points) and x.dtype == np.float64
        assert np.array_equal(np.isnan(x[0]), np.isnan(x[1]))
    assert ds.points3d_reference.shape == (3, points)
    assert ds.track_ids.shape == (points,)
    # Cheirality as the README states it: positive depth of every observed point, det(M) < 0.
    X = np.vstack([ds.points3d_reference, np.ones(points)])
    for P, seen in zip(ds.Ps, ds.visibility()):
        assert np.all((P @ X)[2, seen] > 0)
        assert np.linalg.det(P[:, :3]) < 0


def test_data_dir_has_both_sets():
    d = D.data_dir()
    assert (d / D.DINOSAUR_DIR / "observations.txt").is_file()
    assert (d / D.CORRIDOR_DIR / "unified" / "observations.txt").is_file()


def test_data_dir_env_override(monkeypatch, tmp_path):
    monkeypatch.setenv("GLOBALOPT_DATA", str(D.data_dir()))
    assert D.load_corridor().n_points == 737
    monkeypatch.setenv("GLOBALOPT_DATA", str(tmp_path))
    with pytest.raises(FileNotFoundError, match="GLOBALOPT_DATA"):
        D.data_dir()


def test_dinosaur_counts_and_reprojection():
    ds = D.load_dinosaur()
    _check_layout(ds, 36, 4983)
    lengths = ds.visibility().sum(axis=0)
    assert ds.n_observations() == 16432
    assert (lengths == 2).sum() == 2300 and (lengths == 3).sum() == 1167 and (lengths == 4).sum() == 584
    assert (lengths >= 7).sum() == 336 and lengths.max() == 21
    e = _errors(ds)
    # data/README.md: RMS 1.761 px, median 0.213 px, max 46.4 px.
    assert np.sqrt(np.mean(e ** 2)) == pytest.approx(1.761, abs=5e-4)
    assert np.median(e) == pytest.approx(0.213, abs=5e-4)
    assert e.max() == pytest.approx(46.4, abs=0.05)
    # Camera centres on the unit circle in z = 0 (turntable).
    C = np.array([np.linalg.svd(P)[2][-1] for P in ds.Ps])
    C = C[:, :3] / C[:, 3:]
    assert np.allclose(np.linalg.norm(C[:, :2], axis=1), 1, atol=1e-3) and np.allclose(C[:, 2], 0, atol=1e-3)


def test_dinosaur_subset324():
    full, ds = D.load_dinosaur(), D.load_dinosaur(subset="324")
    _check_layout(ds, 36, 324)
    assert ds.name == "dinosaur324" and len(set(ds.track_ids.tolist())) == 324
    assert ds.visibility().sum(axis=0).min() >= 7 and ds.n_observations() == 2691
    for xs, xf in zip(ds.points2d, full.points2d):
        assert np.array_equal(xs, xf[:, ds.track_ids], equal_nan=True)
    e = _errors(ds)
    # data/README.md: 2691 observations, RMS 0.562 px, median 0.335 px, max 3.59 px.
    assert np.sqrt(np.mean(e ** 2)) == pytest.approx(0.562, abs=5e-4)
    assert np.median(e) == pytest.approx(0.335, abs=5e-4)
    assert e.max() == pytest.approx(3.59, abs=5e-3)
    with pytest.raises(ValueError):
        D.load_dinosaur(subset="100")


def test_corridor_counts_and_reprojection():
    ds = D.load_corridor()
    _check_layout(ds, 11, 737)
    lengths = ds.visibility().sum(axis=0)
    assert ds.n_observations() == 4035 and lengths.min() == 3 and lengths.max() == 11
    e = _errors(ds)
    # data/README.md: RMS 0.554 px, median 0.279 px, max 9.72 px.
    assert np.sqrt(np.mean(e ** 2)) == pytest.approx(0.554, abs=5e-4)
    assert np.median(e) == pytest.approx(0.279, abs=5e-4)
    assert e.max() == pytest.approx(9.72, abs=5e-3)


def test_corridor_unified_equals_vgg_originals():
    """unified/ is what VGG's bt.*.P, bt.p3d, bt.nview-corners and bt.*.corners say."""
    ds = D.load_corridor()
    d = D.data_dir() / D.CORRIDOR_DIR
    for k, P in enumerate(ds.Ps):
        assert np.array_equal(P, np.loadtxt(d / f"bt.{k:03d}.P"))
    assert np.array_equal(ds.points3d_reference, np.loadtxt(d / "bt.p3d").T)
    rows = [line.split() for line in (d / "bt.nview-corners").read_text().splitlines() if line.strip()]
    assert len(rows) == 737
    for k, x in enumerate(ds.points2d):
        corners = np.loadtxt(d / f"bt.{k:03d}.corners")
        for i, row in enumerate(rows):
            if row[k] == "*":
                assert np.isnan(x[0, i])
            else:
                assert np.array_equal(x[:, i], corners[int(row[k])])


def test_data_files_unmodified():
    """data/SHA256SUMS: the copies are byte for byte the shared data's files."""
    import hashlib

    d = D.data_dir()
    if not (d / "SHA256SUMS").is_file():
        pytest.skip(f"no SHA256SUMS in {d}")
    for line in (d / "SHA256SUMS").read_text().splitlines():
        digest, name = line.split(maxsplit=1)
        assert hashlib.sha256((d / name).read_bytes()).hexdigest() == digest, name
