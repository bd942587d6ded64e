"""Camera and rigid-body geometry shared by the 2D grasp pose and the 3D pipeline."""

from __future__ import annotations

import numpy as np

from perception.errors import GraspkitError


def backproject(depth: np.ndarray, K: np.ndarray) -> np.ndarray:
    """HxW depth (metres, NaN = none) -> HxWx3 camera-frame points (x right, y down, z forward)."""
    h, w = depth.shape
    out = np.empty((h, w, 3))
    z = out[..., 2]
    z[:] = depth
    # the pixel grid broadcast, not meshed: the same arithmetic, a third of the time
    np.divide((np.arange(w, dtype=np.float64) - K[0, 2])[None, :] * z, K[0, 0], out=out[..., 0])
    np.divide((np.arange(h, dtype=np.float64) - K[1, 2])[:, None] * z, K[1, 1], out=out[..., 1])
    return out


def pixel_ray(u: float, v: float, K: np.ndarray) -> np.ndarray:
    """Camera-frame point at depth 1 through pixel (u, v)."""
    return np.array([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], 1.0])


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
