"""Oracles for projective maps P^n → P^m (resection, homographies, any n ≥ m): numpy / scipy / cv2 only.

Conventions (Hartley & Zisserman; Kahl et al. IJCV 2008 §4.2): a map is an (m+1)×(n+1) matrix H with
y ~ H (X, 1); point i has depth g_i = h_{m+1}·(X_i, 1) and residual r_i = (h_k·(X_i, 1) / g_i − y_ik)_k
in the target; the costs are L2_L2 Σ‖r_i‖², L2_L1 Σ‖r_i‖₂, L1_L1 Σ‖r_i‖₁. H and −H are the same map,
so a matrix is *feasible* (cheiral) when all its depths have one strict sign; ``cost`` scores the
feasible ones and gives +inf otherwise. ``in_front`` is the stricter test for a returned matrix: every
depth > 0 with its own sign.

- :func:`dlt`: the normalised DLT (H&Z §4.4, Hartley normalisation of both point sets) for any n ≥ m;
- :func:`refine_l2`: Levenberg–Marquardt (MINPACK through scipy) on the squared residuals, in the
  tangent space of the unit sphere of matrices (the scale gauge removed);
- :func:`refine_robust`: L2_L1 / L1_L1 by iteratively reweighted Gauss–Newton (weights 1/‖r_i‖₂ or
  1/|r_ik|, each step accepted only if it lowers the true cost, depths kept positive), then Powell on
  the true cost (+inf where a depth is not positive) to get off a kink where the weights stall;
- :func:`local_baseline`: what a practitioner runs, "cv2-style": DLT, LM, and for the L1 norms IRLS
  and Powell from the LM point;
- :func:`multistart`: the baseline plus ≥ 50 perturbed starts about the DLT, an affine fit (always
  in front) and the truth when given; starts and end points with a non-positive depth are rejected;
  the result is judged by the true cost, so whatever the search does, what it returns is an honest
  upper bound on the optimum (the certified lower bound may never exceed it);
- scenes: the paper's §6.1 resection setup, random homographies (with outliers), P³→P³ and P²→P¹;
- data: the CMP planar pairs and per-camera resection problems from the real datasets.
"""

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares, minimize

from . import data as _data

NORMS = ("L2_L2", "L2_L1", "L1_L1")
_HERE = Path(__file__).resolve()
CMP_SCENES = ("adam", "Boston", "BostonLib", "BruggeSquare", "BruggeTower", "CapitalRegion", "Eiffel",
              "ExtremeZoom", "LePoint1", "LePoint3")


# ----- geometry and costs ---------------------------------------------------------------------

def _rows(a):
    a = np.asarray(a, dtype=np.float64)
    return a.reshape(len(a), -1) if a.ndim != 2 else a


def homog(X):
    """N×n → N×(n+1) with a column of ones."""
    X = _rows(X)
    return np.hstack([X, np.ones((len(X), 1))])


def depths(H, src):
    """g_i = h_{m+1}·(X_i, 1), shape (N,)."""
    return homog(src) @ np.asarray(H, dtype=np.float64)[-1]


def project(H, src):
    """Target points N×m of the source points under H (depth-0 points give inf/NaN)."""
    Y = homog(src) @ np.asarray(H, dtype=np.float64).T
    with np.errstate(divide="ignore", invalid="ignore"):
        return Y[:, :-1] / Y[:, -1:]


def residuals(H, src, dst):
    return project(H, src) - _rows(dst)


def term_costs(r, norm):
    """Per-point cost of residuals r (N×m)."""
    if norm == "L2_L2":
        return np.sum(r * r, axis=1)
    if norm == "L2_L1":
        return np.sqrt(np.sum(r * r, axis=1))
    if norm == "L1_L1":
        return np.sum(np.abs(r), axis=1)
    raise ValueError(norm)


def feasible(H, src):
    """All depths of one strict sign (H and −H are the same map)."""
    g = depths(H, src)
    return bool(np.all(g > 0) or np.all(g < 0))


def in_front(H, src):
    """Every depth strictly positive with H's own sign (what the library promises for its output)."""
    return bool(np.all(depths(H, src) > 0))


def cost(H, src, dst, norm="L2_L2"):
    """The true cost of H (pixels, target units); +inf unless H is feasible (cheirality)."""
    if H is None or not np.all(np.isfinite(H)) or not feasible(H, src):
        return np.inf
    c = float(np.sum(term_costs(residuals(H, src, dst), norm)))
    return c if np.isfinite(c) else np.inf


def orient(H, src):
    """H scaled to unit Frobenius norm, signed so that most depths are positive."""
    H = np.asarray(H, dtype=np.float64)
    H = H / np.linalg.norm(H)
    return -H if np.sum(np.sign(depths(H, src))) < 0 else H


def min_points(n, m):
    """⌈((m+1)(n+1) − 1)/m⌉: the fewest correspondences that determine a P^n → P^m map."""
    return -(-((m + 1) * (n + 1) - 1) // m)


# ----- normalised DLT ---------------------------------------------------------------------------

def hartley(P):
    """(k+1)×(k+1) similarity taking the N×k points to centroid 0 and mean distance √k."""
    P = _rows(P)
    k = P.shape[1]
    c = P.mean(axis=0)
    d = np.mean(np.linalg.norm(P - c, axis=1))
    s = np.sqrt(k) / d if d > 0 else 1.0
    T = np.eye(k + 1)
    T[:k, :k] *= s
    T[:k, k] = -s * c
    return T


def _apply(T, P):
    Q = homog(P) @ T.T
    return Q[:, :-1] / Q[:, -1:]


def dlt(src, dst):
    """Normalised DLT: for every point and target coordinate k, (h_k − y_k h_{m+1})·X = 0, least squares
    over unit vec(H) in Hartley-normalised coordinates, mapped back; unit norm, most depths positive."""
    src, dst = _rows(src), _rows(dst)
    n, m = src.shape[1], dst.shape[1]
    Ts, Td = hartley(src), hartley(dst)
    X, Y = homog(_apply(Ts, src)), _apply(Td, dst)
    N = len(X)
    A = np.zeros((N * m, (m + 1) * (n + 1)))
    for k in range(m):
        A[k::m, k * (n + 1):(k + 1) * (n + 1)] = X
        A[k::m, m * (n + 1):] = -Y[:, k:k + 1] * X
    h = np.linalg.svd(A)[2][-1]
    Hn = h.reshape(m + 1, n + 1)
    return orient(np.linalg.solve(Td, Hn) @ Ts, src)


# ----- local refinement -------------------------------------------------------------------------

class _Frame:
    """The problem in Hartley-normalised coordinates: residuals scale by s (the target similarity),
    so minimisers are those of the caller's problem."""

    def __init__(self, src, dst):
        self.src, self.dst = _rows(src), _rows(dst)
        self.n, self.m = self.src.shape[1], self.dst.shape[1]
        self.Ts, self.Td = hartley(self.src), hartley(self.dst)
        self.X = homog(_apply(self.Ts, self.src))
        self.Y = _apply(self.Td, self.dst)

    def to_frame(self, H):
        Hn = self.Td @ np.asarray(H, dtype=np.float64) @ np.linalg.inv(self.Ts)
        Hn /= np.linalg.norm(Hn)
        return -Hn if np.sum(np.sign(self.X @ Hn[-1])) < 0 else Hn

    def to_caller(self, Hn):
        return orient(np.linalg.solve(self.Td, Hn) @ self.Ts, self.src)

    def resid_jac(self, Hn):
        """Residuals r (N×m) in the frame, depths g, and dr/dvec(Hn) ((N·m)×((m+1)(n+1)), row-major)."""
        m, n1 = self.m, self.n + 1
        num = self.X @ Hn[:m].T
        g = self.X @ Hn[m]
        with np.errstate(divide="ignore", invalid="ignore"):
            q = num / g[:, None]
        r = q - self.Y
        N = len(g)
        J = np.zeros((N, m, (m + 1) * n1))
        Xg = self.X / g[:, None]
        for k in range(m):
            J[:, k, k * n1:(k + 1) * n1] = Xg
            J[:, k, m * n1:] = -q[:, k:k + 1] * Xg
        return r, g, J.reshape(N * m, -1)


def _tangent(Hn):
    """Orthonormal basis of vec(Hn)^⊥ (the unit sphere's tangent space at Hn)."""
    v = Hn.ravel() / np.linalg.norm(Hn)
    Q = np.linalg.svd(v[None, :])[2][1:].T
    return Q


def _lsq(frame, Hn0, fun_jac, max_nfev=200):
    """Least squares over Hn = Hn0 + reshape(Q δ); returns the normalised end matrix, or None when it
    ends with a non-positive depth or non-finite values."""
    Q = _tangent(Hn0)
    shape = Hn0.shape

    def mat(d):
        return Hn0 + (Q @ d).reshape(shape)

    def f(d):
        v, _ = fun_jac(mat(d))
        return np.where(np.isfinite(v), v, 1e12)

    def j(d):
        _, J = fun_jac(mat(d))
        J = J @ Q
        return np.where(np.isfinite(J), J, 0.0)

    nres = len(f(np.zeros(Q.shape[1])))
    method = "lm" if nres >= Q.shape[1] else "trf"
    try:
        res = least_squares(f, np.zeros(Q.shape[1]), jac=j, method=method, x_scale="jac", xtol=1e-14,
                            ftol=1e-14, gtol=1e-14, max_nfev=max_nfev)
    except (ValueError, np.linalg.LinAlgError):
        return None
    H = mat(res.x)
    H /= np.linalg.norm(H)
    if not np.all(np.isfinite(H)):
        return None
    g = frame.X @ H[-1]
    return H if np.all(g > 0) else None


def _l2_fun(frame):
    def fj(Hn):
        r, g, J = frame.resid_jac(Hn)
        if not np.all(g > 0):
            return np.full(r.size, 1e6), np.zeros_like(J)
        return r.ravel(), J
    return fj


def _frame_cost(frame, Hn, norm):
    """The true cost in frame units (+inf unless every depth is > 0)."""
    g = frame.X @ Hn[-1]
    if not np.all(g > 0):
        return np.inf
    r = (frame.X @ Hn[:-1].T) / g[:, None] - frame.Y
    c = float(np.sum(term_costs(r, norm)))
    return c if np.isfinite(c) else np.inf


def refine_l2(src, dst, H0, frame=None):
    """LM on Σ‖r‖² from H0 (caller coordinates); the end matrix (caller coordinates) or None."""
    frame = frame or _Frame(src, dst)
    Hn0 = frame.to_frame(H0)
    if not np.all(frame.X @ Hn0[-1] > 0):
        return None
    Hn = _lsq(frame, Hn0, _l2_fun(frame))
    return None if Hn is None else frame.to_caller(Hn)


def _powell(frame, Hn0, norm, maxfev=None):
    Q = _tangent(Hn0)

    def f(d):
        H = Hn0 + (Q @ d).reshape(Hn0.shape)
        return _frame_cost(frame, H / np.linalg.norm(H), norm)

    c0 = f(np.zeros(Q.shape[1]))
    if not np.isfinite(c0):
        return Hn0, c0
    with np.errstate(all="ignore"), warnings.catch_warnings():  # Brent's bracketing meets +inf
        warnings.simplefilter("ignore", RuntimeWarning)
        res = minimize(f, np.zeros(Q.shape[1]), method="Powell",
                       options=dict(xtol=1e-10, ftol=1e-13, maxfev=maxfev or 400 * Q.shape[1]))
    if res.fun < c0:
        H = Hn0 + (Q @ res.x).reshape(Hn0.shape)
        return H / np.linalg.norm(H), float(res.fun)
    return Hn0, c0


def _irls(frame, Hn, norm, iters=300, floor=1e-10):
    """Iteratively reweighted Gauss–Newton for the L1 norms (weights 1/‖r_i‖ or 1/|r_ik|, floored),
    each step accepted only if it lowers the true cost (backtracking), depths kept positive."""
    c = _frame_cost(frame, Hn, norm)
    if not np.isfinite(c):
        return Hn, c
    for _ in range(iters):
        r, g, J = frame.resid_jac(Hn)
        Q = _tangent(Hn)
        JQ = J @ Q
        if norm == "L2_L1":
            w = 1.0 / np.maximum(np.sqrt(np.sum(r * r, axis=1)), floor)
            w = np.repeat(w, r.shape[1])
        else:
            w = 1.0 / np.maximum(np.abs(r.ravel()), floor)
        sw = np.sqrt(w)
        try:
            d = np.linalg.lstsq(sw[:, None] * JQ, -sw * r.ravel(), rcond=None)[0]
        except np.linalg.LinAlgError:
            break
        step, improved = 1.0, False
        for _ in range(30):
            H2 = Hn + (Q @ (step * d)).reshape(Hn.shape)
            H2 /= np.linalg.norm(H2)
            c2 = _frame_cost(frame, H2, norm)
            if c2 < c:
                improved = True
                break
            step *= 0.5
        if not improved:
            break
        rel = (c - c2) / max(c, 1e-300)
        Hn, c = H2, c2
        if rel < 1e-13:
            break
    return Hn, c


def refine_robust(src, dst, H0, norm, frame=None, polish=True, iters=300):
    """L2_L1 / L1_L1 from H0 (caller coordinates): iteratively reweighted Gauss–Newton with a
    backtracking line search on the true cost, then (polish) Nelder–Mead and Powell on the true cost,
    restarted while they help. Returns (H caller coordinates, true cost): never worse than H0."""
    frame = frame or _Frame(src, dst)
    Hn = frame.to_frame(H0)
    if not np.isfinite(_frame_cost(frame, Hn, norm)):
        return None, np.inf
    Hn, c = _irls(frame, Hn, norm, iters=iters)
    if polish:  # Powell gets IRLS off a kink where its weights stall; IRLS then converges again
        Hp, cp = _powell(frame, Hn, norm, maxfev=200 * Hn.size)
        if cp < c:
            Hn, c = _irls(frame, Hp, norm, iters=iters)
    H = frame.to_caller(Hn)
    return H, cost(H, src, dst, norm)


def affine_fit(src, dst):
    """Least-squares affine map y ≈ A X + b as an (m+1)×(n+1) matrix: every depth is 1 (a feasible
    start whatever the data)."""
    src, dst = _rows(src), _rows(dst)
    W = np.linalg.lstsq(homog(src), dst, rcond=None)[0]  # (n+1)×m
    H = np.zeros((dst.shape[1] + 1, src.shape[1] + 1))
    H[:-1] = W.T
    H[-1, -1] = 1.0
    return H / np.linalg.norm(H)


def local_baseline(src, dst, norm="L2_L2"):
    """The cv2-style local answer: normalised DLT, LM on the squared error, and for the L1 norms the
    continuation + Powell from the LM point. Returns (H or None, true cost)."""
    frame = _Frame(src, dst)
    H = dlt(src, dst)
    if not feasible(H, src):
        return None, np.inf
    H2 = refine_l2(src, dst, H, frame)
    if H2 is not None and cost(H2, src, dst, "L2_L2") <= cost(H, src, dst, "L2_L2"):
        H = H2
    if norm == "L2_L2":
        return H, cost(H, src, dst, norm)
    Hr, cr = refine_robust(src, dst, H, norm, frame)
    c0 = cost(H, src, dst, norm)
    return (Hr, cr) if cr <= c0 else (H, c0)


@dataclass
class MultiStart:
    cost: float  # best true cost found (+inf if no feasible end point)
    H: np.ndarray  # its matrix (caller coordinates, unit norm, depths > 0)
    n_starts: int  # starts tried (feasible ones)
    n_rejected: int  # starts or end points thrown out for a non-positive depth
    costs: np.ndarray  # the true cost of every end point (for how many distinct minima there are)


def multistart(src, dst, norm="L2_L2", n_starts=60, seed=0, truth=None, polish_best=2):
    """Best local minimum from the baseline, the DLT, an affine fit, the truth (if given) and
    ≥ n_starts perturbations of them (relative sizes 1 %–30 % of the normalised matrix; a start with
    depths of both signs is rejected). L2_L2: LM from every start; L1 norms: IRLS from every start,
    then the full refine_robust (IRLS + Powell) on the best polish_best ends."""
    rng = np.random.default_rng(seed)
    frame = _Frame(src, dst)
    src, dst = frame.src, frame.dst
    anchors = []
    Hb, _ = local_baseline(src, dst, norm)
    for H in (Hb, dlt(src, dst), affine_fit(src, dst), truth):
        if H is not None and feasible(H, src):
            anchors.append(frame.to_frame(orient(H, src)))
    if not anchors:
        return MultiStart(np.inf, None, 0, 0, np.zeros(0))
    starts, rejected = list(anchors), 0
    scales = (0.01, 0.03, 0.1, 0.3)
    tries = 0
    while len(starts) < n_starts + len(anchors) and tries < 20 * n_starts:
        tries += 1
        A = anchors[tries % len(anchors)]
        P = A + scales[tries % len(scales)] * rng.normal(size=A.shape) / np.sqrt(A.size)
        P /= np.linalg.norm(P)
        if np.all(frame.X @ P[-1] > 0):
            starts.append(P)
        elif np.all(frame.X @ P[-1] < 0):
            starts.append(-P)
        else:
            rejected += 1
    ends = []
    for S in starts:
        if norm == "L2_L2":
            E = _lsq(frame, S, _l2_fun(frame))
        else:  # IRLS from the start itself: an L2 step first would send every start to one basin
            E, _ = _irls(frame, S, norm, iters=40)
        if E is None or not np.isfinite(_frame_cost(frame, E, norm)):
            rejected += 1
            continue
        ends.append((_frame_cost(frame, E, norm), E))
    ends.sort(key=lambda t: t[0])
    if norm != "L2_L2":
        polished = []
        for c, E in ends[:polish_best]:
            if np.isfinite(c):
                H, _ = refine_robust(src, dst, frame.to_caller(E), norm, frame, polish=True)
                if H is not None:
                    En = frame.to_frame(H)
                    polished.append((_frame_cost(frame, En, norm), En))
        ends = sorted(polished + ends, key=lambda t: t[0])
    costs = np.array([cost(frame.to_caller(E), src, dst, norm) for _, E in ends])
    if not len(ends) or not np.isfinite(costs.min()):
        return MultiStart(np.inf, None, len(starts), rejected, costs)
    k = int(np.argmin(costs))
    H = frame.to_caller(ends[k][1])
    return MultiStart(float(costs[k]), H, len(starts), rejected, costs)


# ----- scenes -----------------------------------------------------------------------------------

def look_at(centre, target=np.zeros(3), rng=None):
    """World → camera rotation of a camera at centre looking at target (optical axis +z)."""
    z = np.asarray(target, float) - np.asarray(centre, float)
    z /= np.linalg.norm(z)
    up = np.array([0.0, 1.0, 0.0]) if abs(z[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    if rng is not None:
        up = up + 0.3 * rng.normal(size=3)
    x = np.cross(up, z)
    x /= np.linalg.norm(x)
    return np.vstack([x, np.cross(z, x), z])


def resection_scene(rng, n_points, sigma=1.0, f=500.0, half_width=1.0, distance=2.0):
    """The paper's §6.1 resection: a camera `distance` units from the origin looking at it (random
    direction, f ≈ 500 px, principal point (320, 240)), n points uniform in the cube
    [−half_width, half_width]³, Gaussian noise σ px. Returns (X N×3, x N×2, P_true)."""
    d = rng.normal(size=3)
    C = distance * d / np.linalg.norm(d)
    R = look_at(C, rng=rng)
    K = np.array([[f * rng.uniform(0.95, 1.05), 0, 320.0], [0, f * rng.uniform(0.95, 1.05), 240.0], [0, 0, 1]])
    P = K @ np.hstack([R, -(R @ C)[:, None]])
    X = rng.uniform(-half_width, half_width, size=(n_points, 3))
    x = project(P, X) + rng.normal(scale=sigma, size=(n_points, 2))
    return X, x, orient(P, X)


def homography_scene(rng, n_points, sigma=1.0, n_outliers=0, outlier_px=(30.0, 200.0)):
    """A plane seen by two cameras: 640×480 image-A points mapped by a random homography with a real
    perspective part (tilts up to ~35°) to image B, kept where the plane is in front and the image
    within 1500 px of B's centre; noise σ px in B; outliers displaced by 30–200 px in B.
    Returns (src N×2 (A), dst N×2 (B), H_true (A → B), inlier mask)."""
    f = 600.0
    K = np.array([[f, 0, 320.0], [0, f, 240.0], [0, 0, 1]])
    N = n_points + n_outliers
    for _ in range(1000):
        ang = rng.uniform(-0.6, 0.6, size=3)
        c, s = np.cos(ang), np.sin(ang)
        R = np.array([[1, 0, 0], [0, c[0], -s[0]], [0, s[0], c[0]]]) @ \
            np.array([[c[1], 0, s[1]], [0, 1, 0], [-s[1], 0, c[1]]]) @ \
            np.array([[c[2], -s[2], 0], [s[2], c[2], 0], [0, 0, 1]])
        t = rng.normal(scale=1.0, size=3)
        H = K @ (R + np.outer(t, [0.0, 0.0, 0.2])) @ np.linalg.inv(K)  # plane z = 5 in camera A
        src = np.column_stack([rng.uniform(0, 640, 4 * N), rng.uniform(0, 480, 4 * N)])
        g = depths(H, src)
        keep = g > 0.2 * np.median(np.abs(g))
        with np.errstate(all="ignore"):
            keep &= np.all(np.abs(project(H, src) - np.array([320, 240])) < 1500, axis=1)
        if keep.sum() >= N:
            src = src[keep][:N]
            break
    else:
        raise RuntimeError("could not place points")
    dst = project(H, src) + rng.normal(scale=sigma, size=(N, 2))
    inl = np.ones(N, dtype=bool)
    if n_outliers:
        idx = rng.choice(N, n_outliers, replace=False)
        ang2 = rng.uniform(0, 2 * np.pi, n_outliers)
        mag = rng.uniform(*outlier_px, n_outliers)
        dst[idx] += np.column_stack([mag * np.cos(ang2), mag * np.sin(ang2)])
        inl[idx] = False
    return src, dst, orient(H, src), inl


def homography3d_scene(rng, n_points, sigma=0.01):
    """P³ → P³: a random 4×4 map near the identity with a perspective row, points in [−1, 1]³ (all at
    depth ≥ 0.5), noise σ in the target. Returns (src, dst, H_true)."""
    H = np.eye(4) + 0.2 * rng.normal(size=(4, 4))
    H[3, :3] = rng.uniform(-0.15, 0.15, 3)
    H[3, 3] = 1.0
    X = rng.uniform(-1, 1, size=(n_points, 3))
    assert np.all(depths(H, X) > 0.5)
    Y = project(H, X) + rng.normal(scale=sigma, size=(n_points, 3))
    return X, Y, orient(H, X)


def line_camera_scene(rng, n_points, sigma=0.5, f=300.0):
    """P² → P¹: a 1D camera in the plane, 2 units from the origin looking at it, points in [−1, 1]²,
    image coordinate u = f·x_c / z_c + 200, noise σ px. Returns (src N×2, dst N×1, H_true 2×3)."""
    a = rng.uniform(0, 2 * np.pi)
    C = 2.0 * np.array([np.cos(a), np.sin(a)])
    z = -C / np.linalg.norm(C)
    x = np.array([z[1], -z[0]])
    R = np.vstack([x, z])
    H = np.array([[f, 200.0], [0, 1.0]]) @ np.hstack([R, -(R @ C)[:, None]])
    X = rng.uniform(-1, 1, size=(n_points, 2))
    y = project(H, X) + rng.normal(scale=sigma, size=(n_points, 1))
    return X, y, orient(H, X)


# ----- real data --------------------------------------------------------------------------------

def cmp_dir():
    for d in (_HERE.parents[2] / "data" / "cmp_homogr_planar", Path("/work/shared/data/cmp_homogr_planar")):
        if (d / "adam_pts.txt").is_file():
            return d
    raise FileNotFoundError("no cmp_homogr_planar data directory")


def load_cmp(scene):
    """One CMP pair: (src = image B points N×2, dst = image A points N×2, flag (N,), H_model B → A).
    The model maps B to A (data/README.md), so residuals are measured in image A."""
    d = cmp_dir()
    a = np.loadtxt(d / f"{scene}_pts.txt")
    H = np.loadtxt(d / f"{scene}_model.txt")
    return a[:, 3:5].copy(), a[:, 0:2].copy(), a[:, 6].astype(int), H


def cmp_sets(scene, within=3.0):
    """{"gt": (src, dst), "tentative": (src, dst)}: the ground-truth matches (flag 1) and the tentative
    ones (flag 0) whose transfer error under the model is below `within` px."""
    src, dst, flag, H = load_cmp(scene)
    err = np.linalg.norm(project(H, src) - dst, axis=1)
    gt = flag == 1
    tent = (flag == 0) & (err < within)
    return {"gt": (src[gt], dst[gt]), "tentative": (src[tent], dst[tent])}


def load_dataset(name):
    return _data.load_dinosaur() if name == "dinosaur" else _data.load_corridor()


def camera_problems(ds):
    """Per camera k: (X N×3 reference 3D points it sees, x N×2 its observations, P_k)."""
    out = []
    X3 = np.asarray(ds.points3d_reference, dtype=np.float64)
    for P, x in zip(ds.Ps, ds.points2d):
        seen = np.isfinite(x[0]) & np.all(np.isfinite(X3), axis=0)
        out.append((np.ascontiguousarray(X3[:, seen].T), np.ascontiguousarray(x[:, seen].T),
                    np.asarray(P, dtype=np.float64)))
    return out


# --- calibrated pose (solvePnPGlobal) -----------------------------------------------------------

POSE_K = np.array([[800.0, 0, 320], [0, 800.0, 240], [0, 0, 1]])


def pose_scene(rng, n, hard):
    """The pose instances of the tests and bench/pnp.py: a random rotation (angle uniform in [0, π)),
    the object centred in front of the camera POSE_K. Standard: points uniform in [−1, 1]³ at 4–8 units,
    1 px noise. Hard (DESIGN §6): near-planar objects (z noise 0.02 around a plane) 8–15 units away,
    8 px noise — where SQPnP + LM can stop in a local minimum. Returns (X N×3, u N×2 px, noise px)."""
    import cv2

    if hard:
        X = np.c_[rng.uniform(-1, 1, (n, 2)), rng.normal(0, 0.02, n)]
        dist, sigma = rng.uniform(8, 15), 8.0
    else:
        X = rng.uniform(-1, 1, (n, 3))
        dist, sigma = rng.uniform(4, 8), 1.0
    w = rng.normal(size=3)
    w *= rng.uniform(0, np.pi) / np.linalg.norm(w)
    R, _ = cv2.Rodrigues(w)
    t = np.array([0.3 * rng.normal(), 0.3 * rng.normal(), dist])
    x = POSE_K @ (R @ X.T + t[:, None])
    return X, (x[:2] / x[2]).T + sigma * rng.normal(size=(n, 2)), sigma
