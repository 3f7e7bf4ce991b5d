"""Projective-geometry helpers shared by the oracles (numpy only, Hartley & Zisserman notation).

Conventions: a camera is a 3×4 matrix P with x ~ P X; a point is in front of P when
(P₃·X)·X₄ > 0 (the sign of the depth, invariant to the scale and sign of the homogeneous X);
costs are per point over the views that see it: L2_L2 Σ‖r‖², L2_L1 Σ‖r‖₂, L1_L1 Σ‖r‖₁ (pixels).
"""

import numpy as np

NORMS = ("L2_L2", "L2_L1", "L1_L1")


def homogeneous(X):
    """3×M (Euclidean) or 4×M → 4×M."""
    X = np.asarray(X, dtype=np.float64)
    if X.ndim == 1:
        X = X[:, None]
    if X.shape[0] == 3:
        return np.vstack([X, np.ones((1, X.shape[1]))])
    return X


def camera_centre(P):
    """Homogeneous centre C (P C = 0), normalised to C₄ = 1 when finite."""
    C = np.linalg.svd(np.asarray(P, dtype=np.float64))[2][-1]
    return C / C[3] if abs(C[3]) > 1e-12 * np.linalg.norm(C) else C


def project(P, X):
    """Image points 2×M of homogeneous or Euclidean points X under P (NaN-free inputs)."""
    y = np.asarray(P, dtype=np.float64) @ homogeneous(X)
    return y[:2] / y[2]


def depth_sign(P, X):
    """(P₃·X)·X₄ per point: > 0 in front of P, < 0 behind (0 on the principal plane / at infinity)."""
    Xh = homogeneous(X)
    return (np.asarray(P, dtype=np.float64)[2] @ Xh) * Xh[3]


def residuals(Ps, xs, X):
    """Residuals r_v (2×M per view) of the M points X in every view, NaN where unseen."""
    Xh = homogeneous(X)
    return [project(P, Xh) - np.asarray(x, dtype=np.float64) for P, x in zip(Ps, xs)]


def term_cost(r, norm):
    """Per-observation cost of residuals r (2×M) under norm; NaN (unseen) stays NaN."""
    if norm == "L2_L2":
        return r[0] ** 2 + r[1] ** 2
    if norm == "L2_L1":
        return np.hypot(r[0], r[1])
    if norm == "L1_L1":
        return np.abs(r[0]) + np.abs(r[1])
    raise ValueError(norm)


def cost(Ps, xs, X, norm="L2_L2"):
    """Cost of each of the M points X (over the views that see it), shape (M,)."""
    terms = np.array([term_cost(r, norm) for r in residuals(Ps, xs, X)])
    return np.nansum(terms, axis=0)


def in_front(Ps, xs, X):
    """True per point when it is strictly in front of every camera that sees it."""
    Xh = homogeneous(X)
    ok = np.ones(Xh.shape[1], dtype=bool)
    for P, x in zip(Ps, xs):
        seen = np.isfinite(np.asarray(x, dtype=np.float64)[0])
        ok &= ~seen | (depth_sign(P, Xh) > 0)
    return ok


def normalise_point_columns(X):
    """Scale homogeneous columns to unit norm (for comparisons up to scale and sign)."""
    X = np.asarray(X, dtype=np.float64)
    return X / np.linalg.norm(X, axis=0, keepdims=True)


def dlt(Ps, obs):
    """Linear triangulation (H&Z §12.2) of one point from [(P, (u, v)), ...]; homogeneous 4-vector,
    sign chosen so that most of its views see it in front."""
    rows = []
    for P, (u, v) in zip(Ps, obs):
        P = np.asarray(P, dtype=np.float64)
        P = P / np.linalg.norm(P)
        rows.append(u * P[2] - P[0])
        rows.append(v * P[2] - P[1])
    A = np.array(rows)
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    X = np.linalg.svd(A)[2][-1]
    if sum(np.sign(depth_sign(P, X[:, None])[0]) for P in Ps) < 0:
        X = -X
    return X


def fundamental_from_cameras(P1, P2):
    """F with x₂ᵀ F x₁ = 0 (H&Z §9.2.2, result 9.9): F = [e']ₓ P₂ P₁⁺, e' = P₂ C₁."""
    P1 = np.asarray(P1, dtype=np.float64)
    P2 = np.asarray(P2, dtype=np.float64)
    C1 = np.linalg.svd(P1)[2][-1]
    e2 = P2 @ C1
    ex = np.array([[0, -e2[2], e2[1]], [e2[2], 0, -e2[0]], [-e2[1], e2[0], 0]])
    F = ex @ P2 @ np.linalg.pinv(P1)
    return F / np.linalg.norm(F)


def as_2xM(x):
    """2×M, N×2 or N×1×2 → 2×M float64."""
    x = np.asarray(x, dtype=np.float64)
    if x.ndim == 3:
        x = x.reshape(-1, 2)
    if x.shape[0] != 2 and x.ndim == 2 and x.shape[1] == 2:
        x = x.T
    return x


def cheirality_feasible(Ps):
    """Whether some point is strictly in front of every camera in Ps (an LP on the cone
    {X : X₄ > 0, P₃·X > 0}; scale-invariant, so ≥ 1 may replace > 0): (finite, with_infinity), the
    second also allowing X₄ = 0 (points at infinity in front, the closure of the first)."""
    from scipy.optimize import linprog

    A = np.array([np.asarray(P, dtype=np.float64)[2] for P in Ps])
    A = A / np.linalg.norm(A, axis=1, keepdims=True)
    out = []
    for x4_lo in (1.0, 0.0):
        res = linprog(np.zeros(4), A_ub=-A, b_ub=-np.ones(len(A)),
                      bounds=[(-1e6, 1e6)] * 3 + [(x4_lo, 1e6)], method="highs")
        out.append(res.status == 0)
    return tuple(out)


def most_interior_point(Ps):
    """Homogeneous X in [−1, 1]⁴ with X₄ ≥ 0 maximising min_i P_i₃·X/‖P_i₃‖ (an LP), or None when
    no point is strictly in front of every camera."""
    from scipy.optimize import linprog

    A = np.array([np.asarray(P, dtype=np.float64)[2] for P in Ps])
    A = A / np.linalg.norm(A, axis=1, keepdims=True)
    # variables (X, t): maximise t s.t. t − A X ≤ 0
    A_ub = np.hstack([-A, np.ones((len(A), 1))])
    res = linprog(np.r_[np.zeros(4), -1.0], A_ub=A_ub, b_ub=np.zeros(len(A)),
                  bounds=[(-1, 1)] * 3 + [(0, 1), (None, 1)], method="highs")
    if res.status != 0 or res.x[4] <= 1e-12:
        return None
    return res.x[:4]
