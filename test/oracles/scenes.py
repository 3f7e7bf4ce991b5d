"""Seeded synthetic cameras and points (realistic K, 640×480 images) and the paper's setups.

Every generator takes a numpy Generator, so a failing instance is reproduced from its seed.
"""

import numpy as np

from .geometry import project

WIDTH, HEIGHT = 640, 480


def intrinsics(f, cx=WIDTH / 2, cy=HEIGHT / 2):
    return np.array([[f, 0, cx], [0, f, cy], [0, 0, 1.0]])


def look_at(centre, target, up=(0, 1, 0), rng=None, roll=0.0):
    """Rotation R (world → camera) of a camera at centre looking at target (optical axis +z)."""
    z = np.asarray(target, float) - np.asarray(centre, float)
    z /= np.linalg.norm(z)
    up = np.asarray(up, float)
    if abs(np.dot(up, z)) > 0.99:
        up = np.array([1.0, 0, 0])
    x = np.cross(up, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    R = np.vstack([x, y, z])
    if roll:
        c, s = np.cos(roll), np.sin(roll)
        R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ R
    return R


def camera(K, R, centre):
    """P = K [R | −R C]."""
    centre = np.asarray(centre, float)
    return K @ np.hstack([R, -(R @ centre)[:, None]])


def random_camera(rng, centre, target, f=None):
    f = rng.uniform(500, 1000) if f is None else f
    K = intrinsics(f, WIDTH / 2 + rng.uniform(-10, 10), HEIGHT / 2 + rng.uniform(-10, 10))
    R = look_at(centre, target + rng.normal(scale=0.02 * np.linalg.norm(target - centre), size=3),
                roll=rng.uniform(-0.2, 0.2))
    return camera(K, R, centre)


def inside(P, X, margin=0.0):
    """True per point if in front of P and projecting inside the image (± margin px)."""
    Xh = np.vstack([X, np.ones((1, X.shape[1]))])
    y = P @ Xh
    with np.errstate(divide="ignore", invalid="ignore"):
        u, v = y[0] / y[2], y[1] / y[2]
    return (y[2] > 0) & (u > -margin) & (u < WIDTH + margin) & (v > -margin) & (v < HEIGHT + margin)


def points_in_view(rng, Ps, n, depth_range, margin=0.0, tries=200):
    """n points seen by every camera in Ps: sampled through random pixels of Ps[0] at depths in
    depth_range (along Ps[0]'s optical axis), kept if inside every image."""
    P0 = Ps[0]
    M = P0[:, :3]
    C = -np.linalg.solve(M, P0[:, 3])
    out = []
    for _ in range(tries):
        m = 4 * n
        uv1 = np.vstack([rng.uniform(0, WIDTH, m), rng.uniform(0, HEIGHT, m), np.ones(m)])
        d = np.linalg.solve(M, uv1)  # rays; depth along the axis: P0[2]·(C + λ d) = λ (third row of M d = 1)
        lam = np.exp(rng.uniform(np.log(depth_range[0]), np.log(depth_range[1]), m))
        X = C[:, None] + d * lam * (np.linalg.norm(M[2]))  # depth (metric) ≈ λ when ‖M₃‖ = 1
        ok = np.ones(m, dtype=bool)
        for P in Ps:
            ok &= inside(P, X, margin)
        out.extend(X[:, ok].T.tolist())
        if len(out) >= n:
            return np.array(out[:n]).T
    raise RuntimeError("could not place points in view")


def observe(rng, Ps, X, sigma):
    """Noisy observations: one 2×M array per camera."""
    return [project(P, X) + rng.normal(scale=sigma, size=(2, X.shape[1])) for P in Ps]


def two_view_pair(rng, kind):
    """A camera pair, the depth range of its points and a noise level, for a category:
    'normal', 'noisy' (σ up to 10 px), 'short' (short baseline), 'distant' (far points),
    'forward' (the second camera ahead of the first along its axis: the epipole in the image)."""
    dist = rng.uniform(4, 10)
    target = np.array([0.0, 0.0, 0.0])
    c1 = np.array([0.0, 0.0, -dist])
    if kind == "short":
        baseline = dist * rng.uniform(0.002, 0.02)
    elif kind == "distant":
        baseline = dist * rng.uniform(0.05, 0.3)
    else:
        baseline = dist * rng.uniform(0.1, 0.6)
    direction = rng.normal(size=3)
    direction[2] *= 0.3
    if kind == "forward":
        direction = np.array([0.0, 0.0, 1.0]) + rng.normal(scale=0.05, size=3)
    direction /= np.linalg.norm(direction)
    c2 = c1 + baseline * direction
    if kind == "distant":
        target = np.array([0.0, 0.0, 100 * dist])
    P1 = random_camera(rng, c1, target)
    P2 = random_camera(rng, c2, target)
    if kind == "distant":
        depth = (30 * dist, 300 * dist)
    else:
        depth = (0.6 * dist, 1.6 * dist)
    if kind == "forward":
        depth = (1.2 * baseline + 0.5 * dist, 1.6 * dist)  # beyond the second camera
    sigma = {"normal": rng.uniform(0.1, 2.0), "noisy": rng.uniform(3.0, 10.0),
             "short": rng.uniform(0.3, 2.0), "distant": rng.uniform(0.3, 2.0),
             "forward": rng.uniform(0.3, 3.0)}[kind]
    return P1, P2, depth, sigma


def n_view_scene(rng, n_views, sigma, radius_range=(3, 8), spread=np.pi / 2):
    """n_views cameras on random positions around the origin (within an angular spread), all
    looking at it; returns (Ps, a function placing points near the origin)."""
    Ps = []
    base = rng.normal(size=3)
    base /= np.linalg.norm(base)
    for _ in range(n_views):
        d = base + rng.normal(scale=spread / 2, size=3)
        d /= np.linalg.norm(d)
        Ps.append(random_camera(rng, d * rng.uniform(*radius_range), np.zeros(3)))
    return Ps


# --- the paper's §2 three-view example -------------------------------------------------------

def paper_three_view(perturb=(0.0, 0.0, 0.0), focal=1.0):
    """Kahl et al. §2 (from Hartley & Kahl): P₀ = [[−3, 1, −8], [−1, −3, −6]] in the plane z = 0
    (a 1D camera of P²), centre (−3, −1, 1); P₁, P₂ by rotating about the origin by ±120°; every
    image point is 3, so the three rays are the line y = −1 and its rotations, a triangle with
    vertices on the circle of radius 2. Lifted to 3D with z observed at 0 by a second image row
    (which adds k²z²/depth² ≥ 0 to the cost, so every minimum keeps z = 0).

    perturb adds (δ₀, δ₁, δ₂) to the three image coordinates (the paper's Fig. 1 is "slightly
    perturbed" so that the three symmetric minima get different costs). The cameras are negated
    so that the triangle lies in front of them (the 2×3 matrix fixes the ray, not its sign).
    Returns (Ps 3×4, xs 2×1 each, the triangle's vertices 3×3 as columns).
    """
    P0 = -np.array([[-3.0, 1.0, -8.0], [-1.0, -3.0, -6.0]])
    Ps, xs = [], []
    for k, ang in enumerate((0.0, 2 * np.pi / 3, -2 * np.pi / 3)):
        c, s = np.cos(ang), np.sin(ang)
        Rinv = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])  # rotation by −ang (homogeneous 2D)
        Q = P0 @ Rinv  # P_k = P₀ R⁻¹: the rays rotate by +ang
        # 3D: X = (x, y, z, w); u = Q₀·(x, y, w) / Q₁·(x, y, w), v = z / Q₁·(x, y, w)
        P = np.array([[Q[0, 0], Q[0, 1], 0.0, Q[0, 2]],
                      [0.0, 0.0, 1.0, 0.0],
                      [Q[1, 0], Q[1, 1], 0.0, Q[1, 2]]])
        P = np.diag([focal, focal, 1.0]) @ P
        Ps.append(P)
        xs.append(np.array([[focal * (3.0 + perturb[k])], [0.0]]))
    verts = np.array([[0.0, 2.0, 0.0], [-np.sqrt(3), -1.0, 0.0], [np.sqrt(3), -1.0, 0.0]]).T
    return Ps, xs, verts


# --- the paper's §6.1 synthetic setups -------------------------------------------------------

def forward_motion(rng, sigma, f=1000.0):
    """Three cameras on a line at 5, 6 and 7 units from the origin, all looking at it (the paper's
    weak "forward motion" geometry); one point in [−1, 1]³. Returns (Ps, xs, X)."""
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    K = intrinsics(f)
    Ps = [camera(K, look_at(axis * d, np.zeros(3)), axis * d) for d in (5.0, 6.0, 7.0)]
    X = rng.uniform(-1, 1, size=(3, 1))
    return Ps, observe(rng, Ps, X, sigma), X


def circle_with_outlier(rng, n_views, sigma=0.01, outlier=0.1, f=1000.0):
    """n_views cameras 10° apart on a circle of radius 2, looking at the origin; iid Gaussian noise
    σ on every coordinate and one coordinate of one observation moved by ±outlier (paper §6.1).
    Returns (Ps, xs, X)."""
    K = intrinsics(f)
    Ps = []
    start = rng.uniform(0, 2 * np.pi)
    for k in range(n_views):
        a = start + np.deg2rad(10.0) * k
        c = 2.0 * np.array([np.cos(a), np.sin(a), 0.0])
        Ps.append(camera(K, look_at(c, np.zeros(3), up=(0, 0, 1)), c))
    X = rng.uniform(-0.2, 0.2, size=(3, 1))
    xs = observe(rng, Ps, X, sigma)
    v = rng.integers(n_views)
    xs[v][rng.integers(2), 0] += outlier * rng.choice([-1.0, 1.0])
    return Ps, xs, X
