"""A TSDF of the 0.30 m workspace cube from depth views (open3d's `UniformTSDFVolume`), shared by
the antipodal sampler's collision check (sim/antipodal.py) and the volumetric grasp net (grasp6d).

The cube is graspkit's workspace square from 5 cm under the table top (z = 0) up: VGN's
[0, 0.3]^3 with its table at z = 0.05, so a voxel index here is a voxel index there. The
truncation is 4 voxels, depth readings beyond 2 m are dropped (VGN's TSDFVolume).
"""

from __future__ import annotations

import numpy as np

from perception.errors import GraspkitError

WORKSPACE = 0.30  # m: the cube's side
ORIGIN = np.array([-WORKSPACE / 2, -WORKSPACE / 2, -0.05])  # the cube's corner in graspkit's world frame


def table_scale(depth: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray, stride: int = 1) -> float:
    """The factor that puts the table back at z = 0: GIGA's dex noise scales the whole depth image
    by one Gamma(1000, 0.001) draw (about 3 %, 2 cm at 0.6 m). Per reading, the scale at which it
    would lie on the table plane; the table's readings are the sharpest peak of those (objects read
    nearer, the background is absent). 1.0 where no peak is found. `stride` > 1: from every
    stride-th pixel of every stride-th row (the grasp net's 50 ms budget; the antipodal sampler's
    table ran with 1)."""
    if stride > 1:
        K = np.asarray(K, float)
        v, u = np.mgrid[0:depth.shape[0]:stride, 0:depth.shape[1]:stride]
        R = np.asarray(T_world_camera, float)[:3, :3]
        ray_z = (R[2, 0] * (u - K[0, 2]) / K[0, 0] + R[2, 1] * (v - K[1, 2]) / K[1, 1] + R[2, 2]).reshape(-1)
        d = np.asarray(depth)[::stride, ::stride].reshape(-1)
    else:
        from perception.geometry import backproject

        ray_z = (backproject(np.ones_like(depth), K).reshape(-1, 3) @ T_world_camera[:3, :3].T)[:, 2]
        d = depth.reshape(-1)
    ok = np.isfinite(d) & (ray_z < -1e-3)
    if ok.sum() < 100:
        return 1.0
    s = -T_world_camera[2, 3] / (ray_z[ok] * d[ok])
    s = s[(s > 0.85) & (s < 1.15)]
    if len(s) < 100:
        return 1.0
    hist, edges = np.histogram(s, bins=300, range=(0.85, 1.15))
    k = int(np.argmax(hist))
    near = s[(s >= edges[max(k - 2, 0)]) & (s <= edges[min(k + 3, len(edges) - 1)])]
    return float(np.median(near))


def integrate(views, resolution: int, size: float = WORKSPACE, origin=ORIGIN) -> tuple[np.ndarray, np.ndarray]:
    """(tsdf, weight) grids (R, R, R), indexed [x, y, z], of `views`: (depth HxW metres with NaN
    for no reading, K 3x3, T_world_camera 4x4) each."""
    import open3d as o3d

    voxel = size / resolution
    vol = o3d.pipelines.integration.UniformTSDFVolume(
        length=size, resolution=int(resolution), sdf_trunc=4 * voxel,
        color_type=o3d.pipelines.integration.TSDFVolumeColorType.NoColor,
        origin=np.asarray(origin, float).reshape(3, 1))
    for depth, K, T in views:
        depth = np.asarray(depth, np.float32)
        K = np.asarray(K, float)
        T = np.asarray(T, float)
        if depth.ndim != 2:
            raise GraspkitError(f"a depth image is H x W, not shape {depth.shape}")
        if K.shape != (3, 3) or T.shape != (4, 4):
            raise GraspkitError(f"a view needs K 3x3 and T_world_camera 4x4, not {K.shape} and {T.shape}")
        if not (np.isfinite(K).all() and np.isfinite(T).all()):
            raise GraspkitError("the camera's K or pose holds NaN or infinity")
        h, w = depth.shape
        rgbd = o3d.geometry.RGBDImage.create_from_color_and_depth(
            o3d.geometry.Image(np.zeros((h, w, 3), np.uint8)), o3d.geometry.Image(np.nan_to_num(depth, nan=0.0)),
            depth_scale=1.0, depth_trunc=2.0, convert_rgb_to_intensity=False)
        vol.integrate(rgbd, o3d.camera.PinholeCameraIntrinsic(w, h, K[0, 0], K[1, 1], K[0, 2], K[1, 2]), np.linalg.inv(T))
    grid = np.asarray(vol.extract_volume_tsdf()).reshape(resolution, resolution, resolution, 2)
    return grid[..., 0].astype(np.float32), grid[..., 1].astype(np.float32)


def vgn_grid(depth, K, T_world_camera, resolution: int = 40, views=None) -> np.ndarray:
    """VGN's network input (`TSDFVolume.get_grid`): (R, R, R) float32, (tsdf + 1) / 2 at observed
    voxels near a surface (|tsdf| < 0.98), 0 elsewhere (free, unseen or deep inside). `views`: more
    (depth, K, T) views to integrate with the first."""
    tsdf, weight = integrate([(depth, K, T_world_camera), *(views or [])], resolution)
    near = (weight > 0) & (tsdf < 0.98) & (tsdf >= -0.98)
    return np.where(near, (tsdf + 1.0) * 0.5, 0.0).astype(np.float32)


def voxel_index(points, resolution: int = 40, size: float = WORKSPACE, origin=ORIGIN) -> np.ndarray:
    """(N, 3) int voxel indices of world points (VGN rounds a grasp's position in voxels)."""
    return np.round((np.asarray(points, float) - origin) / (size / resolution)).astype(int)


def voxel_centres(resolution: int = 40, size: float = WORKSPACE, origin=ORIGIN) -> np.ndarray:
    """(R, R, R, 3) world positions of the voxel indices (the points voxel_index maps to them)."""
    i = np.arange(resolution) * (size / resolution)
    return np.stack(np.meshgrid(i, i, i, indexing="ij"), -1) + origin
