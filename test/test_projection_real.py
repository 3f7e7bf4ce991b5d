"""Certified projective maps on real data (issue 4): the CMP planar pairs and real resection.

- CMP "homogr" pairs (data/README.md §4; the model maps image B to image A, so src = B, dst = A and
  residuals are in A): the 8 ground-truth matches (flag 1) and the tentative matches within 3 px of
  the ground-truth H. Certified; never above ``cv2.findHomography(src, dst, 0)`` in the L2_L2 cost, nor
  above the ground-truth H; the robust norms never above the local baseline; every tentative match
  (outliers included) through RANSAC never above cv2's RANSAC H on the same inliers.
- Resection of every dinosaur camera (36) and every corridor camera (11) from the points it sees,
  3D points from the data's reconstruction (dinosaur: the derived L2 triangulation; corridor: VGG's
  bt.p3d), L2_L2, relTol 1 %: all certified, LB ≤ cost, cost ≤ the reprojection cost of the dataset's
  own camera (a feasible point: every observed point has a positive depth), and ≤ LM started from that
  camera and from the DLT.
"""

import time

import cv2
import numpy as np
import pytest

import globalopt as g
from oracles import projection as O

FLOAT = 1e-9
NORMS = {"L2_L2": g.NORM_L2_L2, "L2_L1": g.NORM_L2_L1, "L1_L1": g.NORM_L1_L1}


def _params(norm="L2_L2"):
    return g.Params(norm=NORMS[norm], numThreads=1, timeLimit=60.0)


def _check(M, rep, src, dst, p, norm="L2_L2"):
    assert rep.status == g.STATUS_OPTIMAL, (rep.brief(), rep.message)
    assert M is not None and O.feasible(M, src)
    c = O.cost(M, src, dst, norm)
    assert c == pytest.approx(rep.cost, rel=1e-6, abs=1e-12), (c, rep.cost)
    assert rep.lowerBound <= rep.cost * (1 + FLOAT) + 1e-12
    assert rep.cost - rep.lowerBound <= max(p.absTol, p.relTol * rep.cost) * (1 + 1e-6) + 1e-12
    return c


# --- CMP planar pairs ----------------------------------------------------------------------------

CMP_CASES = [(s, k) for s in O.CMP_SCENES for k in ("gt", "tentative")]


def test_cmp_sets_are_as_documented():
    """The counts of data/README.md (tentative < 3 px column, 8 ground-truth matches per scene)."""
    within3 = {"adam": 19, "Boston": 308, "BostonLib": 50, "BruggeSquare": 13, "BruggeTower": 45,
               "CapitalRegion": 60, "Eiffel": 68, "ExtremeZoom": 3, "LePoint1": 42, "LePoint3": 16}
    for s, n in within3.items():
        sets = O.cmp_sets(s)
        assert len(sets["gt"][0]) == 8 and len(sets["tentative"][0]) == n, s
        src, dst = sets["gt"]
        _, _, _, H = O.load_cmp(s)
        assert np.max(np.linalg.norm(O.project(H, src) - dst, axis=1)) < 1e-9  # B → A, bundle-adjusted


@pytest.mark.parametrize("scene,kind", CMP_CASES)
def test_cmp_homography_never_above_cv2(scene, kind):
    src, dst = O.cmp_sets(scene)[kind]
    if len(src) < 4:  # ExtremeZoom has 3 tentative matches within 3 px: both refuse
        assert scene == "ExtremeZoom" and kind == "tentative"
        with pytest.raises(cv2.error):
            cv2.findHomography(src, dst, 0)
        with pytest.raises(g.error, match="src"):
            g.estimateProjectionGlobal(src, dst, _params())
        return
    p = _params()
    H, mask, rep = g.findHomographyGlobal(src, dst, 0, params=p, return_report=True)
    c = _check(H, rep, src, dst, p)
    assert np.all(mask == 1) and abs(H[2, 2] - 1) <= 4e-16
    Hc, _ = cv2.findHomography(src, dst, 0)
    cc = O.cost(Hc, src, dst)
    assert np.isfinite(cc)
    assert c <= cc * (1 + FLOAT) + 1e-12, (c, cc)
    _, _, _, Hm = O.load_cmp(scene)
    cm = O.cost(Hm, src, dst)
    assert np.isfinite(cm) and c <= cm * (1 + FLOAT) + 1e-12, (c, cm)
    assert rep.lowerBound <= min(cc, cm) * (1 + FLOAT) + 1e-12
    if kind == "gt":  # exactly consistent matches: an exact fit, certified at ~0
        assert c <= 1e-12


@pytest.mark.parametrize("norm", ["L2_L1", "L1_L1"])
@pytest.mark.parametrize("scene", [s for s in O.CMP_SCENES if s != "ExtremeZoom"])
def test_cmp_robust_norms_never_above_the_local_baseline(scene, norm):
    src, dst = O.cmp_sets(scene)["tentative"]
    p = _params(norm)
    M, rep = g.estimateProjectionGlobal(src, dst, p)
    c = _check(M, rep, src, dst, p, norm)
    assert O.in_front(M, src)
    Hb, cb = O.local_baseline(src, dst, norm)
    assert np.isfinite(cb)
    assert c <= cb * (1 + 1e-6) + 1e-12, (c, cb)  # 1e-6: a kink located by first-order iterations
    assert rep.lowerBound <= cb * (1 + FLOAT) + 1e-12


@pytest.mark.parametrize("scene", O.CMP_SCENES)
def test_cmp_ransac_never_above_cv2_ransac_on_the_same_inliers(scene):
    src, dst, flag, _ = O.load_cmp(scene)
    src, dst = src[flag == 0], dst[flag == 0]  # every tentative match, outliers included
    H, mask, rep = g.findHomographyGlobal(src, dst, cv2.RANSAC, 3.0, return_report=True)
    assert mask.shape == (len(src), 1) and mask.dtype == np.uint8
    m = mask.ravel().astype(bool)
    Hc, mc = cv2.findHomography(src, dst, cv2.RANSAC, 3.0)
    assert Hc is not None
    if m.sum() < 4:  # no model from the library's OpenCV: nothing certified, nothing returned
        assert H is None and rep.status != g.STATUS_OPTIMAL
        return
    p = _params()
    c = _check(H, rep, src[m], dst[m], p)
    cc = O.cost(Hc, src[m], dst[m])
    c0 = O.cost(cv2.findHomography(src[m], dst[m], 0)[0], src[m], dst[m])
    assert c <= min(cc, c0) * (1 + FLOAT) + 1e-12, (c, cc, c0)


# --- real resection --------------------------------------------------------------------------------

@pytest.fixture(scope="module", params=["dinosaur", "corridor"])
def resection_runs(request):
    name = request.param
    ds = O.load_dataset(name)
    p = _params()
    runs = []
    for k, (X, x, P) in enumerate(O.camera_problems(ds)):
        t0 = time.perf_counter()
        M, rep = g.estimateProjectionGlobal(X, x, p)
        wall = time.perf_counter() - t0
        runs.append(dict(k=k, X=X, x=x, P=P, M=M, rep=rep, wall=wall))
    t = np.array([r["rep"].timeTotal for r in runs])
    print(f"\n{name}: {len(runs)} cameras, {min(len(r['X']) for r in runs)}–{max(len(r['X']) for r in runs)} "
          f"points; time per camera mean {1e3 * t.mean():.1f} ms, median {1e3 * np.median(t):.1f} ms, max "
          f"{1e3 * t.max():.1f} ms; SOCPs per camera mean {np.mean([r['rep'].socpSolves for r in runs]):.1f}, "
          f"splits max {max(r['rep'].iterations for r in runs)}")
    for r in runs:
        print(f"  camera {r['k']:2d} ({len(r['X'])} points): {r['rep'].brief()}")
    return name, p, runs


def test_real_resection_counts(resection_runs):
    name, _, runs = resection_runs
    assert len(runs) == {"dinosaur": 36, "corridor": 11}[name]
    assert min(len(r["X"]) for r in runs) >= 100


def test_real_resection_every_camera_certified(resection_runs):
    name, p, runs = resection_runs
    bad = [(r["k"], r["rep"].brief(), r["rep"].message) for r in runs if r["rep"].status != g.STATUS_OPTIMAL]
    assert not bad, bad
    for r in runs:
        c = _check(r["M"], r["rep"], r["X"], r["x"], p)
        assert O.in_front(r["M"], r["X"]), (name, r["k"])
        assert r["M"].shape == (3, 4) and abs(np.linalg.norm(r["M"]) - 1) < 1e-9
        assert c == pytest.approx(r["rep"].cost, rel=1e-6)


def test_real_resection_never_above_the_dataset_camera(resection_runs):
    """The stored camera is a feasible point (all observed depths positive): the certified cost is never
    above its reprojection cost, and the certified LB never above it."""
    name, p, runs = resection_runs
    for r in runs:
        assert O.in_front(r["P"], r["X"])
        cP = O.cost(r["P"], r["X"], r["x"])
        assert r["rep"].cost <= cP * (1 + FLOAT) + 1e-12, (name, r["k"], r["rep"].cost, cP)
        assert r["rep"].lowerBound <= cP * (1 + FLOAT)


def test_real_resection_never_above_local_minima(resection_runs):
    """LM from the dataset's camera and the DLT + LM baseline are local minima (feasible): never below
    the certified LB, never below the certified cost."""
    name, p, runs = resection_runs
    for r in runs:
        X, x = r["X"], r["x"]
        H1 = O.refine_l2(X, x, r["P"])
        _, cb = O.local_baseline(X, x)
        c1 = O.cost(H1, X, x) if H1 is not None else np.inf
        best = min(c1, cb)
        assert np.isfinite(best), (name, r["k"])
        assert r["rep"].cost <= best * (1 + FLOAT) + 1e-12, (name, r["k"], r["rep"].cost, c1, cb)
        assert r["rep"].lowerBound <= best * (1 + FLOAT) + 1e-12
