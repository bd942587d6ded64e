"""The tool part model's preprocessing, once for training (datamodules/tool_parts.py) and planning
(graspkit.tasks.grasp6d.predictor.PartsPredictor): an observed cloud (world frame, table top z = 0) and
its colours as per-point features, and a batch of clouds padded to one length with a mask channel.

Features per point, in the cloud's own frame on the table (the centroid in x, y; x along the long axis
of the points in the table plane, by PCA; z up, the height above the table kept: which side is up is
informative): x, y, z in decimetres (a tool's size is informative, so no rescaling beyond the unit),
the normal in that frame, and the point's RGB in [0, 1] (grips are often coloured apart from the metal).
The long axis's sign is arbitrary: training flips the frame (`flip`), so the net sees both.
"""

from __future__ import annotations

import numpy as np

from perception.errors import GraspkitError

CHANNELS = 9  # x, y, z, nx, ny, nz, r, g, b (the mask channel comes on top in a batch)
REGIONS = ("neither", "use", "handover")  # sim/tools.py regions.txt's labels 0, 1, 2
GREY = 0.5  # the colour channels of a view without RGB


def point_colours(points: np.ndarray, rgb: np.ndarray | None, K: np.ndarray, T_world_camera: np.ndarray) -> np.ndarray:
    """(N, 3) RGB in [0, 1] of world points seen in one view: the pixel each projects to (grey without an image)."""
    points = np.asarray(points, np.float64)
    if rgb is None:
        return np.full((len(points), 3), GREY, np.float32)
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] < 3:
        raise GraspkitError(f"the view's RGB must be H x W x 3, not {rgb.shape}")
    T = np.linalg.inv(np.asarray(T_world_camera, np.float64))
    p = points @ T[:3, :3].T + T[:3, 3]
    uv = (p @ np.asarray(K, np.float64).T)[:, :2] / np.clip(p[:, 2:3], 1e-6, None)
    h, w = rgb.shape[:2]
    u = np.clip(np.round(uv[:, 0]).astype(int), 0, w - 1)
    v = np.clip(np.round(uv[:, 1]).astype(int), 0, h - 1)
    return (rgb[v, u, :3].astype(np.float32) / 255.0)


def part_features(points: np.ndarray, normals: np.ndarray, colours: np.ndarray | None = None) -> np.ndarray:
    """(N, 9) float32 features of an observed cloud (module docstring)."""
    points, normals = np.asarray(points, np.float64), np.asarray(normals, np.float64)
    if points.ndim != 2 or points.shape[1] != 3 or normals.shape != points.shape:
        raise GraspkitError(f"tool part features need (N, 3) points and normals, not {points.shape} and {normals.shape}")
    if not len(points):
        raise GraspkitError("tool part features of an empty cloud")
    if not (np.isfinite(points).all() and np.isfinite(normals).all()):
        raise GraspkitError("the cloud holds NaN or infinity")
    colours = np.full((len(points), 3), GREY) if colours is None else np.asarray(colours, np.float64)
    if colours.shape != points.shape:
        raise GraspkitError(f"tool part features need one RGB per point, not {colours.shape} for {len(points)} points")
    xy = points[:, :2] - points[:, :2].mean(0)
    axis = np.linalg.svd(xy, full_matrices=False)[2][0] if len(points) >= 2 else np.array([1.0, 0.0])
    R = np.array([[axis[0], axis[1]], [-axis[1], axis[0]]])  # world x, y -> (along the long axis, across it)
    local = np.concatenate([xy @ R.T, points[:, 2:3]], 1) * 10.0
    n = np.concatenate([normals[:, :2] @ R.T, normals[:, 2:3]], 1)
    return np.concatenate([local, n, colours], 1).astype(np.float32)


def flip(features: np.ndarray, along: bool, across: bool) -> np.ndarray:
    """The same cloud in its frame with the long axis (`along`) and/or the cross axis (`across`) reversed."""
    out = features.copy()
    for axis, on in ((0, along), (1, across)):
        if on:
            out[..., axis] *= -1
            out[..., 3 + axis] *= -1
    return out


def padded(clouds: list[np.ndarray]) -> np.ndarray:
    """(B, N_max, C + 1) float32: each cloud's features, then a mask channel (1 a point, 0 padding)."""
    n = max((len(c) for c in clouds), default=1)
    channels = clouds[0].shape[1] if clouds else CHANNELS
    out = np.zeros((len(clouds), max(n, 1), channels + 1), np.float32)
    for i, c in enumerate(clouds):
        out[i, :len(c), :channels] = c
        out[i, :len(c), channels] = 1.0
    return out
