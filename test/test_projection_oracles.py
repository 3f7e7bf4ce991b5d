"""Certified projective maps against oracles the project did not write (issue 4, DESIGN.md §9).

- Resection in the paper's §6.1 setup (a camera 2 units from the origin looking at it, f ≈ 500 px,
  points in the cube [−1, 1]³, σ = 1 px; 6, 10, 20, 50 and 100 points; also σ = 5 px) under all three
  norms: certified, LB ≤ cost, never beaten by a multi-start local search (≥ 50 starts, scipy) by more
  than the certificate's tolerance, never above the cv2-style DLT + LM baseline, and the certified LB
  never above any cost the search attains.
- 2D homographies on random instances: never above ``cv2.findHomography(src, dst, 0)``; with outliers
  and RANSAC / LMEDS / RHO / USAC: never above cv2's robust H (or cv2's method 0) on the same inliers.
- A 3D homography (P³ → P³) and a 1D camera (P² → P¹) against the multi-start search.
- Minimal cases (6-point camera, 4-point homography, 5-point P³ → P³ and P² → P¹): cost ≈ 0, certified.
- Cheirality: a 4-point homography whose exact fit puts points behind (a "bow-tie"): the answer keeps
  every point in front and is still never beaten by the feasible multi-start.

One-sided comparisons use the certificate's own tolerance max(absTol, relTol·cost) where the certified
answer may legitimately be above the optimum, and a 1e-9 relative slack (floating point) against local
answers the polish should reach. Random data is seeded from the test's name.
"""

import time
import zlib

import cv2
import numpy as np
import pytest

import globalopt as g
from oracles import projection as O

NORMS = {"L2_L2": g.NORM_L2_L2, "L2_L1": g.NORM_L2_L1, "L1_L1": g.NORM_L1_L1}
FLOAT = 1e-9
# Slack against a local answer the polish should reach too: floating point for L2_L2 (LM converges
# quadratically); for the L1 norms the minimum sits on a kink that first-order iterations (the
# library's IRLS, the oracle's IRLS + Powell) locate to ~1e-9–1e-8 relative, so 1e-6 (the
# benchmarks' worse_than_local threshold).
LOCAL_SLACK = {"L2_L2": FLOAT, "L2_L1": 1e-6, "L1_L1": 1e-6}


def _rng(name):
    return np.random.default_rng(zlib.crc32(name.encode()))


def _params(norm="L2_L2", **kw):
    kw.setdefault("numThreads", 1)
    kw.setdefault("timeLimit", 60.0)  # a hang becomes STATUS_TIME_LIMIT: a failure with a message
    return g.Params(norm=NORMS[norm], **kw)


def _tol(p, c):
    return max(p.absTol, p.relTol * c)


def _solve(src, dst, p, norm):
    """estimateProjectionGlobal + the report's invariants: certified, unit norm, every depth > 0, the
    reported cost the true cost of the returned matrix, LB ≤ cost, gap = cost − LB within tolerance."""
    src, dst = np.asarray(src, float), np.asarray(dst, float)
    t0 = time.perf_counter()
    M, rep = g.estimateProjectionGlobal(src, dst, p)
    wall = time.perf_counter() - t0
    assert rep.status == g.STATUS_OPTIMAL, (rep.brief(), rep.message)
    assert M is not None and M.dtype == np.float64
    assert M.shape == (dst.shape[1] + 1, src.shape[1] + 1)
    assert abs(np.linalg.norm(M) - 1) < 1e-9
    assert O.in_front(M, src), np.min(O.depths(M, src))
    c = O.cost(M, src, dst, norm)
    assert c == pytest.approx(rep.cost, rel=1e-6, abs=1e-12), (c, rep.cost)
    assert rep.lowerBound <= rep.cost * (1 + FLOAT) + 1e-12, (rep.lowerBound, rep.cost)
    assert rep.cost - rep.lowerBound <= _tol(p, rep.cost) * (1 + 1e-6) + 1e-12, rep.brief()
    assert rep.gap == pytest.approx(rep.cost - rep.lowerBound, rel=1e-9, abs=1e-12)
    return M, rep, wall


def _against_multistart(src, dst, norm, p, rep, truth=None, seed=0, n_starts=60):
    ms = O.multistart(src, dst, norm, n_starts=n_starts, seed=seed, truth=truth)
    assert ms.n_starts >= 50 and np.isfinite(ms.cost), (ms.n_starts, ms.cost)
    # the search never beats the certified cost by more than the certificate's tolerance ...
    assert rep.cost <= ms.cost + _tol(p, rep.cost) + FLOAT * ms.cost, (rep.cost, ms.cost)
    # ... and no cost it attains is below the certified lower bound
    assert rep.lowerBound <= ms.cost * (1 + FLOAT) + 1e-12, (rep.lowerBound, ms.cost)
    return ms


# --- resection, the paper's §6.1 setup ---------------------------------------------------------

def _resection_cases():
    cases = []
    for norm in NORMS:
        for n in (6, 10, 20, 50, 100):
            seeds = 3 if norm == "L2_L2" else (2 if n <= 20 else 1)
            cases += [(norm, n, 1.0, s) for s in range(seeds)]
        cases += [(norm, n, 5.0, 0) for n in (6, 20)]
    return cases


@pytest.mark.parametrize("norm,n,sigma,seed", _resection_cases())
def test_resection_section_6_1(norm, n, sigma, seed):
    rng = _rng(f"resection-{n}-{sigma}-{seed}")  # the same scene for every norm
    X, x, P = O.resection_scene(rng, n, sigma=sigma)
    p = _params(norm)
    M, rep, wall = _solve(X, x, p, norm)
    ms = _against_multistart(X, x, norm, p, rep, truth=P, seed=seed)
    Hb, cb = O.local_baseline(X, x, norm)
    assert np.isfinite(cb)
    assert rep.cost <= cb * (1 + LOCAL_SLACK[norm]) + 1e-12, (rep.cost, cb)
    assert rep.lowerBound <= cb * (1 + FLOAT) + 1e-12
    print(f"\nresection {norm} n={n} σ={sigma}: ours {rep.cost:.6g} (LB {rep.lowerBound:.6g}, "
          f"{1e3 * wall:.1f} ms, {rep.socpSolves} SOCPs, {rep.iterations} splits), multi-start "
          f"{ms.cost:.6g} ({ms.n_starts} starts), baseline {cb:.6g}")


def test_resection_noise_free_recovers_the_camera():
    rng = _rng("resection-exact")
    for n in (6, 7, 20):
        X, x, P = O.resection_scene(rng, n, sigma=0.0)
        for norm in NORMS:
            p = _params(norm)
            M, rep, _ = _solve(X, x, p, norm)
            assert rep.cost <= 1e-8, (n, norm, rep.cost)
            assert np.linalg.norm(M - P) < 1e-6, (n, norm, M, P)


# --- 2D homographies ---------------------------------------------------------------------------

@pytest.mark.parametrize("n,seed", [(4, 0), (4, 1), (5, 0), (8, 0), (8, 1), (20, 0), (20, 1), (50, 0),
                                    (100, 0), (300, 0)])
def test_homography_never_above_cv2_method_0(n, seed):
    rng = _rng(f"homography-{n}-{seed}")
    src, dst, Ht, _ = O.homography_scene(rng, n, sigma=1.0)
    Hc, mc = cv2.findHomography(src, dst, 0)
    assert Hc is not None and O.feasible(Hc, src)  # the scene keeps cv2's answer cheiral
    cc = O.cost(Hc, src, dst)
    p = _params()
    H, mask, rep = g.findHomographyGlobal(src, dst, 0, params=p, return_report=True)
    assert rep.status == g.STATUS_OPTIMAL, (rep.brief(), rep.message)
    assert H.shape == (3, 3) and H.dtype == np.float64 and abs(H[2, 2] - 1) <= 4e-16  # as cv2's (H·(1/h₃₃))
    assert mask.shape == (n, 1) and mask.dtype == np.uint8 and np.all(mask == 1)
    assert O.feasible(H, src)
    assert O.cost(H, src, dst) == pytest.approx(rep.cost, rel=1e-6, abs=1e-12)
    assert rep.cost <= cc * (1 + FLOAT) + 1e-12, (rep.cost, cc)
    assert rep.lowerBound <= cc * (1 + FLOAT) + 1e-12
    # the same problem through estimateProjectionGlobal: the same certified cost
    M, rep2, _ = _solve(src, dst, p, "L2_L2")
    assert rep2.cost == pytest.approx(rep.cost, rel=1e-9, abs=1e-12)
    assert np.allclose(M / M[2, 2], H, rtol=1e-9, atol=1e-12)
    if n == 4:
        assert rep.cost <= 1e-10 and cc <= 1e-6  # minimal: an exact fit


@pytest.mark.parametrize("norm", ["L2_L1", "L1_L1"])
@pytest.mark.parametrize("n", [6, 20, 60])
def test_homography_robust_norms_against_multistart(norm, n):
    rng = _rng(f"homography-{norm}-{n}")
    src, dst, Ht, _ = O.homography_scene(rng, n, sigma=1.0)
    p = _params(norm)
    M, rep, _ = _solve(src, dst, p, norm)
    _against_multistart(src, dst, norm, p, rep, truth=Ht)
    H, mask, rep2 = g.findHomographyGlobal(src, dst, 0, params=p, return_report=True)
    assert rep2.status == g.STATUS_OPTIMAL and abs(H[2, 2] - 1) <= 4e-16
    assert rep2.cost == pytest.approx(rep.cost, rel=1e-9, abs=1e-12)


ROBUST_METHODS = {"RANSAC": cv2.RANSAC, "LMEDS": cv2.LMEDS, "RHO": cv2.RHO, "USAC_DEFAULT": cv2.USAC_DEFAULT,
                  "USAC_MAGSAC": cv2.USAC_MAGSAC}


@pytest.mark.parametrize("method", list(ROBUST_METHODS))
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_homography_robust_methods_never_above_cv2_on_the_same_inliers(method, seed):
    rng = _rng(f"homography-outliers-{seed}")
    src, dst, Ht, inl = O.homography_scene(rng, 60, sigma=0.7, n_outliers=25)
    code = ROBUST_METHODS[method]
    H, mask, rep = g.findHomographyGlobal(src, dst, code, 3.0, return_report=True)
    assert mask.shape == (85, 1) and mask.dtype == np.uint8 and set(np.unique(mask)) <= {0, 1}
    m = mask.ravel().astype(bool)
    assert not np.any(m & ~inl), np.flatnonzero(m & ~inl)  # outliers are 30–200 px off, threshold 3
    # OpenCV's mask comes from its best minimal-sample model: RHO keeps ~3/4 of these inliers
    assert m.sum() >= 0.5 * inl.sum(), (m.sum(), inl.sum())
    assert rep.status == g.STATUS_OPTIMAL, (rep.brief(), rep.message)
    assert H.shape == (3, 3) and abs(H[2, 2] - 1) <= 4e-16
    ours = O.cost(H, src[m], dst[m])
    assert ours == pytest.approx(rep.cost, rel=1e-6, abs=1e-12)
    # cv2's own robust answer, evaluated on the inliers we used, is a feasible point of our problem
    Hc, mc = cv2.findHomography(src, dst, code, 3.0)
    cc = O.cost(Hc, src[m], dst[m])
    assert np.isfinite(cc)
    assert rep.cost <= cc * (1 + FLOAT) + 1e-12, (rep.cost, cc)
    # so is cv2's DLT + LM on exactly those inliers
    H0, _ = cv2.findHomography(src[m], dst[m], 0)
    c0 = O.cost(H0, src[m], dst[m])
    assert rep.cost <= c0 * (1 + FLOAT) + 1e-12, (rep.cost, c0)
    assert rep.lowerBound <= min(cc, c0) * (1 + FLOAT) + 1e-12


# --- P³ → P³ and P² → P¹ -----------------------------------------------------------------------

@pytest.mark.parametrize("norm", list(NORMS))
@pytest.mark.parametrize("n", [8, 20, 50])
def test_homography_3d_against_multistart(norm, n):
    rng = _rng(f"homography3d-{n}")
    X, Y, Ht = O.homography3d_scene(rng, n)
    p = _params(norm)
    M, rep, _ = _solve(X, Y, p, norm)
    assert M.shape == (4, 4)
    _against_multistart(X, Y, norm, p, rep, truth=Ht)


@pytest.mark.parametrize("norm", list(NORMS))
@pytest.mark.parametrize("n", [8, 20, 50])
def test_line_camera_p2_to_p1_against_multistart(norm, n):
    rng = _rng(f"line-camera-{n}")
    X, y, Ht = O.line_camera_scene(rng, n)
    p = _params(norm)
    M, rep, _ = _solve(X, y, p, norm)
    assert M.shape == (2, 3)
    _against_multistart(X, y, norm, p, rep, truth=Ht)


# --- minimal cases -----------------------------------------------------------------------------

def _minimal_cases():
    return [("camera6", 6), ("homography4", 4), ("homography3d5", 5), ("line5", 5)]


@pytest.mark.parametrize("norm", list(NORMS))
@pytest.mark.parametrize("kind,n", _minimal_cases())
def test_minimal_cases_fit_exactly_and_certify(kind, n, norm):
    rng = _rng(f"minimal-{kind}")
    for trial in range(3):
        if kind == "camera6":
            src, dst, Ht = O.resection_scene(rng, n, sigma=0.0)  # 12 equations, 11 dof: exact only without noise
        elif kind == "homography4":
            src, dst, Ht, _ = O.homography_scene(rng, n, sigma=1.0)
        elif kind == "homography3d5":
            src, dst, Ht = O.homography3d_scene(rng, n)
        else:
            src, dst, Ht = O.line_camera_scene(rng, n)
        assert len(src) == O.min_points(src.shape[1], dst.shape[1])
        Hd = O.dlt(src, dst)
        assert O.cost(Hd, src, dst) <= 1e-12 * (1 + np.abs(dst).max()) ** 2  # an exact, cheiral fit exists
        p = _params(norm)
        M, rep, _ = _solve(src, dst, p, norm)
        assert rep.cost <= 1e-8, (kind, norm, trial, rep.cost)
        assert rep.lowerBound <= rep.cost


def test_minimal_camera_with_noise_against_multistart():
    """Six noisy points: one residual degree of freedom, cost > 0."""
    rng = _rng("minimal-camera-noisy")
    for trial in range(3):
        X, x, P = O.resection_scene(rng, 6, sigma=1.0)
        for norm in NORMS:
            p = _params(norm)
            M, rep, _ = _solve(X, x, p, norm)
            _against_multistart(X, x, norm, p, rep, truth=P, seed=trial)


# --- cheirality ----------------------------------------------------------------------------------

def _twisted_grid():
    """A 3×3 grid whose target swaps two corners (+ 1 px noise): the unconstrained least-squares fit
    (the DLT) has depths of both signs; the cheiral optimum lies inside the feasible set."""
    src = np.array([[i, j] for i in (0.0, 50.0, 100.0) for j in (0.0, 50.0, 100.0)])
    dst = src.copy()
    dst[[2, 8]] = dst[[8, 2]]
    return src, dst + _rng("twisted-grid").normal(size=dst.shape)


@pytest.mark.parametrize("norm", list(NORMS))
def test_twisted_grid_keeps_every_point_in_front(norm):
    src, dst = _twisted_grid()
    Hd = O.dlt(src, dst)
    assert not O.feasible(Hd, src)  # what a DLT-only method would return is not a valid answer
    p = _params(norm)
    M, rep, _ = _solve(src, dst, p, norm)  # checks every depth > 0
    ms = _against_multistart(src, dst, norm, p, rep, n_starts=100)
    assert np.min(O.depths(ms.H, src)) > 0.1 * np.max(O.depths(ms.H, src))  # an interior optimum
    H, mask, rep2 = g.findHomographyGlobal(src, dst, 0, params=p, return_report=True)
    assert rep2.status == g.STATUS_OPTIMAL and O.feasible(H, src)
    assert rep2.cost == pytest.approx(rep.cost, rel=1e-9)


@pytest.mark.parametrize("norm", list(NORMS))
def test_bow_tie_status_is_truthful(norm):
    """Four corners of a square onto a crossed quadrilateral: the exact fit sends a point behind, and
    the cheiral infimum is not attained (the multi-start's best maps drive a depth to 0). Whatever the
    status, the answer must be honest: a returned matrix keeps every point in front and costs what the
    report says, and OPTIMAL is claimed only with a lower bound that no feasible cost beats."""
    src = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0]])
    dst = np.array([[0.0, 0.0], [100.0, 0.0], [0.0, 100.0], [100.0, 100.0]]) + 1.0
    Hd = O.dlt(src, dst)
    assert not O.feasible(Hd, src) and float(np.sum(O.residuals(Hd, src, dst) ** 2)) < 1e-12
    p = _params(norm)
    M, rep = g.estimateProjectionGlobal(src, dst, p)
    ms = O.multistart(src, dst, norm, n_starts=100)
    assert np.isfinite(ms.cost)
    assert rep.lowerBound <= ms.cost * (1 + FLOAT) + 1e-12, (rep.brief(), ms.cost)
    assert rep.lowerBound <= rep.cost
    if M is not None:
        assert O.in_front(M, src)
        assert O.cost(M, src, dst, norm) == pytest.approx(rep.cost, rel=1e-6)
    else:
        assert rep.status != g.STATUS_OPTIMAL
    if rep.status == g.STATUS_OPTIMAL:
        assert rep.cost <= ms.cost + _tol(p, rep.cost) + FLOAT * ms.cost
    else:
        assert rep.status in (g.STATUS_NUMERICAL_ERROR, g.STATUS_ITERATION_LIMIT) and rep.message, rep.brief()


# Six points, 8 px of noise (samples/paper_experiments.py, Figure 6's setup): a camera centred on the
# fourth point fits the other five at 191.65 px², which is also the best proper camera found.
_DEGENERATE_6 = np.array([
    [9.4732575499458016e-01, 3.6074281787752027e-01, 5.9675936280318975e-01, -1.1599392729052900e+02, 2.0137236384880083e+02],
    [6.4277420778061600e-01, -4.1221047401382349e-01, 6.2920395544414931e-01, -7.9376061821844985e+01, 5.0462232763550659e+01],
    [-5.2464511174631245e-01, -8.9557331267638030e-01, 2.2230161216657085e-01, -6.9830398112516917e+01, -2.0738434834731163e+02],
    [-5.8735299712427125e-01, 2.3238066547703085e-01, 3.6422710123825408e-01, -1.4370221447914975e+02, -8.9817358007250306e+01],
    [3.2556994701078334e-01, 1.1735513181960044e-01, 8.8114462446729735e-01, -1.8414096268122492e+02, 1.0691557309897308e+02],
    [8.1537273524920550e-01, 8.9248301559821241e-01, 5.9274224895820438e-01, -1.2670218102339869e+02, 3.3213959044552331e+02]])


def test_near_minimal_resection_without_an_optimum_says_so():
    """Where cameras converging to a degenerate one (centred on a data point) fit the data as well as
    any proper camera, the cost has no minimiser and the sublevel set is unbounded: the report must
    not certify, must say why, and what it returns must be a real camera costing what it says. The
    degenerate fit is found here independently (scipy least squares over cameras centred on X_k)."""
    from scipy.optimize import least_squares

    X, x = _DEGENERATE_6[:, :3], _DEGENERATE_6[:, 3:]
    M, rep = g.estimateProjectionGlobal(X, x, g.Params(numThreads=1))
    assert rep.status == g.STATUS_NUMERICAL_ERROR, rep.brief()
    assert "not attained" in rep.message and "degenerate" in rep.message, rep.message
    assert M is not None and O.in_front(M, X)
    assert O.cost(M, X, x) == pytest.approx(rep.cost, rel=1e-9)
    best = np.inf
    for k in range(6):
        others = [i for i in range(6) if i != k]

        def fun(a, k=k, others=others):
            A = a.reshape(3, 3)
            D = np.hstack([A, (-A @ X[k])[:, None]])
            return O.residuals(D, X[others], x[others]).ravel()

        for a0 in (M[:, :3].ravel(), np.eye(3).ravel() * 500):
            a = least_squares(fun, a0, method="lm", xtol=1e-15, ftol=1e-15, max_nfev=5000).x
            A = a.reshape(3, 3)
            D = np.hstack([A, (-A @ X[k])[:, None]])
            if O.in_front(D, X[others]):
                best = min(best, float(np.sum(fun(a) ** 2)))
    # The infimum (approached by P_t = D + t·P, t → 0, with P sending X_k onto x_k) is at most `best`,
    # and no worse than what the search returned: nothing was left uncertified that had a minimiser.
    assert best <= rep.cost * (1 + 1e-6), (best, rep.cost)
