"""6-DoF grasps on a workspace TSDF: the volumetric grasp net's input, its training targets and the
decoding of its output volumes into ranked grasps (VGN's post-processing). Shared by the label
datamodule, the task's runner, its predictor and the physics benchmark's planner.

A grasp is graspkit's (sim/protocol.py `Grasp`): its frame's x is the closing direction, z the
approach, the origin the middle of the finger pads. Its voxel is the TSDF voxel holding VGN's TCP,
`TCP_BACK` behind that point along the approach: in free space in front of the surface, where VGN's
valid-voxel mask keeps it (the pads' middle lies inside the object for most grasps).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from perception.errors import GraspkitError
from perception.tsdf import ORIGIN, WORKSPACE, table_scale, vgn_grid

HALF_TURN = np.diag([-1.0, -1.0, 1.0])  # a half turn about the approach: the other finger order
TCP_BACK = 0.0214  # m: VGN's TCP (6.2 cm from the flange) behind the pads' middle (8.34 cm); sim/vgn.py's constants
SCALE_STRIDE = 4  # table_scale from every 4th pixel and row: under 1 ms instead of 25 (the same scale to 1e-8)


def observation_grid(depth, K, T_world_camera, resolution: int = 40) -> np.ndarray:
    """The net's (R, R, R) input from one depth view: the depth rescaled so the table reads z = 0
    (undoes a global depth scale, as the antipodal sampler), then VGN's TSDF grid."""
    depth = np.asarray(depth, np.float32)
    if depth.ndim != 2:
        raise GraspkitError(f"a depth image is H x W, not shape {depth.shape}")
    if not np.isfinite(depth).any():
        raise GraspkitError("the depth image has no valid reading (all NaN)")
    K, T = np.asarray(K, float), np.asarray(T_world_camera, float)
    if K.shape != (3, 3) or T.shape != (4, 4):
        raise GraspkitError(f"a camera needs K 3x3 and T_world_camera 4x4, not {K.shape} and {T.shape}")
    return vgn_grid(depth * table_scale(depth, K, T, stride=SCALE_STRIDE), K, T, resolution)


def voxel_of(points, resolution: int = 40) -> np.ndarray:
    """(N, 3) voxel indices holding world points (the TSDF's voxels: i covers origin + [i, i + 1) voxel)."""
    return np.floor((np.asarray(points, float) - ORIGIN) / (WORKSPACE / resolution)).astype(int)


def net_point(T_world_grasp: np.ndarray) -> np.ndarray:
    """(N, 3) the points whose voxels hold grasps (N, 4, 4): VGN's TCP, `TCP_BACK` back along the approach."""
    T = np.asarray(T_world_grasp, float).reshape(-1, 4, 4)
    return T[:, :3, 3] - TCP_BACK * T[:, :3, 2]


def voxel_centre(idx, resolution: int = 40) -> np.ndarray:
    return ORIGIN + (np.asarray(idx, float) + 0.5) * (WORKSPACE / resolution)


def quaternions(R: np.ndarray) -> np.ndarray:
    """(N, 2, 4) xyzw quaternions of grasp rotations (N, 3, 3) and of their half-turned twins."""
    from scipy.spatial.transform import Rotation

    R = np.asarray(R, float).reshape(-1, 3, 3)
    return np.stack([Rotation.from_matrix(R).as_quat(), Rotation.from_matrix(R @ HALF_TURN).as_quat()], 1)


@dataclass
class GraspTargets:
    """A scene's executed grasps as the net's targets (only grasps whose voxel lies in the grid)."""

    idx: np.ndarray  # (n, 3) int voxel indices
    label: np.ndarray  # (n,) float 1 = success
    quats: np.ndarray  # (n, 2, 4) float
    width: np.ndarray  # (n,) opening in voxels


def targets(grasps: list[dict], rule: str = "vgn", resolution: int = 40) -> GraspTargets:
    """A scene record's grasps (sim/labels6d.py) as targets; `rule`: vgn (VGN's success) or lifted
    (and the object's lowest point 2 cm over the table)."""
    if rule not in ("vgn", "lifted"):
        raise GraspkitError(f"label rule must be vgn or lifted, not {rule!r}")
    if not grasps:
        return GraspTargets(np.zeros((0, 3), int), np.zeros(0, np.float32), np.zeros((0, 2, 4), np.float32),
                            np.zeros(0, np.float32))
    T = np.array([g["T_world_grasp"] for g in grasps], float)
    idx = voxel_of(net_point(T), resolution)
    inside = np.all((idx >= 0) & (idx < resolution), axis=1)
    label = np.array([g["success"] and (rule == "vgn" or g["lifted"]) for g in grasps], np.float32)
    width = np.array([g["width"] for g in grasps], np.float32) / (WORKSPACE / resolution)
    return GraspTargets(idx[inside], label[inside], quaternions(T[inside, :3, :3]).astype(np.float32), width[inside])


def rotate_quarter(grid: np.ndarray, t: GraspTargets, k: int) -> tuple[np.ndarray, GraspTargets]:
    """The scene turned k quarter turns about the vertical through the workspace centre (VGN's
    augmentation): exact on the grid (np.rot90), the grasps' voxels and rotations with it."""
    from scipy.spatial.transform import Rotation

    k = int(k) % 4
    if k == 0:
        return grid, t
    n = grid.shape[0]
    grid = np.rot90(grid, k, axes=(0, 1)).copy()
    x, y = t.idx[:, 0].copy(), t.idx[:, 1].copy()
    for _ in range(k):  # np.rot90 moves [x, y] to [n - 1 - y, x]
        x, y = n - 1 - y, x
    idx = np.stack([x, y, t.idx[:, 2]], 1)
    turn = Rotation.from_rotvec([0.0, 0.0, k * np.pi / 2])
    quats = np.stack([(turn * Rotation.from_quat(t.quats[:, j])).as_quat() for j in (0, 1)], 1) if len(t.idx) else t.quats
    return grid, GraspTargets(idx, t.label, quats.astype(np.float32), t.width)


@dataclass
class DecodeConfig:
    sigma: float = 1.0  # Gaussian smoothing of the quality volume (voxels), VGN's
    threshold: float = 0.9  # quality a grasp needs (VGN's 0.90)
    nms: int = 4  # non-maximum suppression window (voxels), VGN's max filter
    min_width: float = 1.33  # openings (voxels) outside [min, max] are no grasp, VGN's
    max_width: float = 9.33
    max_grasps: int = 10  # grasps returned at most, best first
    near_surface: int = 2  # voxels a grasp may lie from observed free space near a surface (VGN's dilation)


def decode(grid: np.ndarray, quality: np.ndarray, rotation: np.ndarray, width: np.ndarray,
           cfg: DecodeConfig | None = None) -> list[dict]:
    """VGN's post-processing of one scene's output volumes (R^3, 4 x R^3, R^3): smoothing, the
    valid-voxel mask (free space near a surface, not inside an object), the opening range, the
    threshold, non-maximum suppression; grasps best first: position (world), 3x3 rotation,
    opening (m), score."""
    from scipy import ndimage
    from scipy.spatial.transform import Rotation

    cfg = cfg or DecodeConfig()
    res = grid.shape[0]
    voxel = WORKSPACE / res
    q = ndimage.gaussian_filter(np.asarray(quality, np.float32), sigma=cfg.sigma, mode="nearest")
    outside = grid > 0.5
    inside = (grid > 1e-3) & (grid < 0.5)
    valid = ndimage.binary_dilation(outside, iterations=cfg.near_surface, mask=~inside)
    q = np.where(valid & (width >= cfg.min_width) & (width <= cfg.max_width), q, 0.0)
    q = np.where(q >= cfg.threshold, q, 0.0)
    peaks = (q == ndimage.maximum_filter(q, size=cfg.nms)) & (q > 0)
    idx = np.argwhere(peaks)
    if not len(idx):
        return []
    scores = q[peaks]
    order = np.argsort(-scores, kind="stable")[: cfg.max_grasps]
    out = []
    for i in order:
        x, y, z = idx[i]
        R = Rotation.from_quat(rotation[:, x, y, z]).as_matrix()
        out.append({"position": voxel_centre(idx[i], res) + TCP_BACK * R[:, 2], "rotation": R,
                    "width": float(np.clip(width[x, y, z] * voxel, 0.0, 0.08)), "score": float(scores[i]),
                    "voxel": [int(x), int(y), int(z)]})
    return out
