"""Camera and rigid-body geometry shared by the 2D grasp pose and the 3D pipeline."""

from __future__ import annotations

import numpy as np

from graspkit.errors import GraspkitError


def backproject(depth: np.ndarray, K: np.ndarray) -> np.ndarray:
    """HxW depth (metres, NaN = none) -> HxWx3 camera-frame points (x right, y down, z forward)."""
    h, w = depth.shape
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    z = depth.astype(np.float64)
    x = (u - K[0, 2]) * z / K[0, 0]
    y = (v - K[1, 2]) * z / K[1, 1]
    return np.stack([x, y, z], axis=-1)


def pixel_ray(u: float, v: float, K: np.ndarray) -> np.ndarray:
    """Camera-frame point at depth 1 through pixel (u, v)."""
    return np.array([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], 1.0])


def fit_plane_ransac(points: np.ndarray, distance: float, iterations: int, seed: int = 0) -> np.ndarray:
    """Plane (a, b, c, d), unit normal, a x + b y + c z + d = 0, with the largest inlier set;
    refined by least squares on the inliers and oriented so the camera (origin) is on its
    positive side (heights above the table are positive)."""
    points = np.asarray(points, dtype=np.float64)
    points = points[np.isfinite(points).all(axis=1)]
    if len(points) < 3:
        raise GraspkitError("plane fitting needs at least 3 valid 3D points")
    rng = np.random.default_rng(seed)
    sample = points if len(points) <= 20000 else points[rng.choice(len(points), 20000, replace=False)]
    best, best_count = None, -1
    triples = rng.integers(0, len(sample), size=(iterations, 3))
    p0, p1, p2 = sample[triples[:, 0]], sample[triples[:, 1]], sample[triples[:, 2]]
    normals = np.cross(p1 - p0, p2 - p0)
    norms = np.linalg.norm(normals, axis=1)
    ok = norms > 1e-12
    normals, p0 = normals[ok] / norms[ok, None], p0[ok]
    if not len(normals):
        raise GraspkitError("plane fitting failed: the points are collinear")
    # Inlier counts for all hypotheses at once, in chunks to bound memory.
    for start in range(0, len(normals), 64):
        n, q = normals[start:start + 64], p0[start:start + 64]
        d = -(n * q).sum(axis=1)
        counts = (np.abs(sample @ n.T + d) < distance).sum(axis=0)
        i = int(np.argmax(counts))
        if counts[i] > best_count:
            best_count, best = int(counts[i]), np.append(n[i], d[i])
    inliers = points[np.abs(points @ best[:3] + best[3]) < distance]
    centre = inliers.mean(axis=0)
    _, _, vt = np.linalg.svd(inliers - centre, full_matrices=False)
    normal = vt[-1]
    plane = np.append(normal, -normal @ centre)
    if plane[3] < 0:  # camera at the origin: signed distance of the origin is d
        plane = -plane
    return plane


def make_transform(R: np.ndarray, t: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    return T


def check_transform(T, name: str = "transform") -> np.ndarray:
    T = np.asarray(T, dtype=np.float64)
    if T.shape != (4, 4) or not np.isfinite(T).all():
        raise GraspkitError(f"{name} must be a finite 4x4 matrix, got shape {T.shape}")
    R = T[:3, :3]
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-5) or not np.isclose(np.linalg.det(R), 1.0, atol=1e-5) \
            or not np.allclose(T[3], [0, 0, 0, 1]):
        raise GraspkitError(f"{name} is not a rigid homogeneous transform (rotation must be orthonormal, last row 0 0 0 1)")
    return T


def rotation_error_deg(R_a: np.ndarray, R_b: np.ndarray) -> float:
    cos = (np.trace(R_a.T @ R_b) - 1.0) / 2.0
    return float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))
