"""solvePnPGlobal against cv2.solvePnP (ITERATIVE, EPNP, SQPNP, each + solvePnPRefineLM): never above
any of them, a certified bound below all of them, and, on a hard near-planar set where SQPnP + LM stops
in a local minimum, lower there; the report's status is truthful; cv2's conventions and bad input."""

import zlib

import cv2
import numpy as np
import pytest

import globalopt as g
from oracles import projection as O

K = O.POSE_K
METHODS = (cv2.SOLVEPNP_ITERATIVE, cv2.SOLVEPNP_EPNP, cv2.SOLVEPNP_SQPNP)


def _rng(tag):
    return np.random.default_rng(zlib.crc32(tag.encode()))


def _instance(rng, n, hard):
    return O.pose_scene(rng, n, hard)[:2]


def _cost(X, u, r, t, dist=None):
    p, _ = cv2.projectPoints(X, r, t, K, dist)
    return float(((p.reshape(-1, 2) - u) ** 2).sum())


def _opencv_costs(X, u):
    out = []
    for m in METHODS:
        try:
            ok, r, t = cv2.solvePnP(X, u, K, None, flags=m)
        except cv2.error:
            continue
        if ok:
            r, t = cv2.solvePnPRefineLM(X, u, K, None, r, t)
            R, _ = cv2.Rodrigues(r)
            # Only poses with every point in front are feasible: ITERATIVE + LM on near-planar objects
            # can end behind the camera (all depths < 0) at a lower "cost" that no real pose attains.
            if np.all((R @ X.T + t.reshape(3, 1))[2] > 0):
                out.append(_cost(X, u, r, t))
    return out


def _check(X, u, p):
    ok, r, t, rep = g.solvePnPGlobal(X, u, K, None, params=p, return_report=True)
    assert ok
    assert r.shape == (3, 1) and t.shape == (3, 1) and r.dtype == np.float64
    c = _cost(X, u, r, t)
    assert abs(c - rep.cost) <= 1e-6 * (1 + c)
    assert rep.lowerBound <= c * (1 + 1e-12)
    if rep.status == g.STATUS_OPTIMAL:
        assert c - rep.lowerBound <= max(p.absTol, p.relTol * c) * (1 + 1e-9)
    theirs = _opencv_costs(X, u)
    assert theirs
    for ct in theirs:
        assert c <= ct * (1 + 1e-9) + 1e-9, (c, theirs)
        assert rep.lowerBound <= ct * (1 + 1e-9) + 1e-12  # every OpenCV pose is feasible
    return rep, c, min(theirs)


@pytest.mark.parametrize("n", [6, 10, 20])
def test_standard_set_certified_and_never_above_opencv(n):
    p = g.Params()
    for j in range(4):
        X, u = _instance(_rng("pnp-standard-%d-%d" % (n, j)), n, False)
        rep, _, _ = _check(X, u, p)
        assert rep.status == g.STATUS_OPTIMAL, rep.brief()


def test_hard_set_finds_what_sqpnp_misses_and_reports_truthfully():
    p = g.Params(timeLimit=5.0)  # a limit hit must be reported as such, with a valid bound
    better = 0
    for j in range(14):
        rng = _rng("pnp-hard-%d" % j)
        X, u = _instance(rng, 5 + j % 2, True)
        rep, ours, theirs = _check(X, u, p)
        assert rep.status in (g.STATUS_OPTIMAL, g.STATUS_TIME_LIMIT, g.STATUS_ITERATION_LIMIT), rep.brief()
        better += ours < theirs * (1 - 1e-6)
    assert better >= 1  # the reason this set exists: SQPnP/EPnP/ITERATIVE + LM stop in a local minimum


def _multistart(X, u, n_starts, rng):
    """cv2.solvePnPRefineLM from n_starts rotations uniform on SO(3) (each with the centroid kept where
    SQPnP puts it), and from the three methods' own results: the lowest cost of a pose in front."""
    ok, r_sq, t_sq = cv2.solvePnP(X, u, K, None, flags=cv2.SOLVEPNP_SQPNP)
    R_sq, _ = cv2.Rodrigues(r_sq)
    c = X.mean(axis=0).reshape(3, 1)
    best = min(_opencv_costs(X, u))
    for _ in range(n_starts):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        w, x, y, z = q
        R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        r0, _ = cv2.Rodrigues(R)
        t0 = t_sq + R_sq @ c - R @ c
        r, t = cv2.solvePnPRefineLM(X, u, K, None, r0, t0.copy(),
                                    criteria=(cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 200, 1e-12))
        Rr, _ = cv2.Rodrigues(r)
        if np.all((Rr @ X.T + t.reshape(3, 1))[2] > 0):
            best = min(best, _cost(X, u, r, t))
    return best


@pytest.mark.parametrize("hard,n,trials", [(True, 5, 6), (True, 6, 6), (False, 6, 3), (False, 30, 2)])
def test_certified_bound_below_a_multistart_local_search(hard, n, trials):
    # The relaxation's validity, tested against a search the project did not write: no pose that 60
    # LM runs from random rotations reach is below the certified bound, and the certified cost is within
    # tolerance of the best of them.
    p = g.Params()
    for j in range(trials):
        rng = _rng("pnp-multistart-%s-%d-%d" % (hard, n, j))
        X, u = _instance(rng, n, hard)
        ok, r, t, rep = g.solvePnPGlobal(X, u, K, None, params=p, return_report=True)
        assert ok and rep.status == g.STATUS_OPTIMAL, rep.brief()
        best = _multistart(X, u, 60, rng)
        assert rep.lowerBound <= best * (1 + 1e-9) + 1e-12, (rep.lowerBound, best)
        assert rep.cost <= best * (1 + p.relTol) + 1e-9, (rep.cost, best)


def test_distortion_is_removed_first():
    rng = _rng("pnp-distortion")
    X, _ = _instance(rng, 12, False)
    dist = np.array([-0.2, 0.05, 0.001, -0.001, 0.0])
    r0, t0 = np.array([[0.1], [-0.2], [0.3]]), np.array([[0.1], [0.0], [6.0]])
    u, _ = cv2.projectPoints(X, r0, t0, K, dist)
    u = u.reshape(-1, 2) + 0.5 * rng.normal(size=(12, 2))
    ok, r, t, rep = g.solvePnPGlobal(X, u, K, dist, return_report=True)
    assert ok and rep.status == g.STATUS_OPTIMAL
    # The cost is measured in the undistorted image: pixels of K applied to the undistorted points.
    und = cv2.undistortPoints(u.reshape(-1, 1, 2), K, dist, P=K).reshape(-1, 2)
    assert abs(_cost(X, und, r, t) - rep.cost) <= 1e-6 * (1 + rep.cost)
    # And the pose is the one OpenCV (with the same distortion model) finds, up to the noise.
    ok2, r2, t2 = cv2.solvePnP(X, u, K, dist, flags=cv2.SOLVEPNP_SQPNP)
    assert np.linalg.norm(r - r2) < 0.05 and np.linalg.norm(t - t2) < 0.2


def test_layouts_and_bad_input():
    X, u = _instance(_rng("pnp-layouts"), 8, False)
    ok1, r1, t1 = g.solvePnPGlobal(X, u, K, None)
    ok2, r2, t2 = g.solvePnPGlobal(X.astype(np.float32).reshape(-1, 1, 3), u.astype(np.float32).reshape(-1, 1, 2),
                                   K, None)
    assert ok1 and ok2 and np.allclose(r1, r2, atol=1e-3) and np.allclose(t1, t2, atol=1e-2)
    with pytest.raises(g.error, match="cameraMatrix"):
        g.solvePnPGlobal(X, u, np.eye(2), None)
    with pytest.raises(g.error, match="cameraMatrix"):
        g.solvePnPGlobal(X, u, np.array([[800, 0, 320], [0, 800, 240], [0, 1, 1.0]]), None)
    with pytest.raises(g.error, match="at least 4"):
        g.solvePnPGlobal(X[:3], u[:3], K, None)
    with pytest.raises(g.error, match="same number"):
        g.solvePnPGlobal(X, u[:7], K, None)
    bad = X.copy()
    bad[2, 1] = np.nan
    with pytest.raises(g.error, match="objectPoints"):
        g.solvePnPGlobal(bad, u, K, None)
    with pytest.raises(g.error, match="params.norm"):
        g.solvePnPGlobal(X, u, K, None, params=g.Params(norm=g.NORM_L2_L1))
