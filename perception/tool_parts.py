"""The tool part model's preprocessing, once for training (datamodules/tool_parts.py) and planning
(graspkit.tasks.grasp6d.predictor.PartsPredictor): an observed cloud (world frame, table top z = 0)
as per-point features, and a batch of clouds padded to one length with a mask channel.

Features per point: x and y about the cloud's centroid, z (height above the table, kept: which side
of a tool is up is informative), and the normal. Metres, not rescaled: a tool's size is informative.
"""

from __future__ import annotations

import numpy as np

from perception.errors import GraspkitError

CHANNELS = 6  # x, y, z, nx, ny, nz (the mask channel comes on top in a batch)
REGIONS = ("neither", "use", "handover")  # sim/tools.py regions.txt's labels 0, 1, 2


def part_features(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """(N, 6) float32 features of an observed cloud (module docstring)."""
    points, normals = np.asarray(points, np.float64), np.asarray(normals, np.float64)
    if points.ndim != 2 or points.shape[1] != 3 or normals.shape != points.shape:
        raise GraspkitError(f"tool part features need (N, 3) points and normals, not {points.shape} and {normals.shape}")
    if not len(points):
        raise GraspkitError("tool part features of an empty cloud")
    if not (np.isfinite(points).all() and np.isfinite(normals).all()):
        raise GraspkitError("the cloud holds NaN or infinity")
    centre = np.array([*points[:, :2].mean(0), 0.0])
    return np.concatenate([points - centre, normals], 1).astype(np.float32)


def turn_about_z(features: np.ndarray, angle: float) -> np.ndarray:
    """Features of the same cloud turned by `angle` about the vertical through its centroid."""
    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]], np.float32)
    out = features.copy()
    out[..., :3] = features[..., :3] @ R.T
    out[..., 3:6] = features[..., 3:6] @ R.T
    return out


def padded(clouds: list[np.ndarray]) -> np.ndarray:
    """(B, N_max, 7) float32: each cloud's features, then a mask channel (1 a point, 0 padding)."""
    n = max((len(c) for c in clouds), default=1)
    out = np.zeros((len(clouds), max(n, 1), CHANNELS + 1), np.float32)
    for i, c in enumerate(clouds):
        out[i, :len(c), :CHANNELS] = c
        out[i, :len(c), CHANNELS] = 1.0
    return out
