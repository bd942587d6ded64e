"""Rendered multi-view captures of real meshes: the nearest real thing to the cognitive-grasp
paper's stereo rig (a Bumblebee2 circling an object on a table), on the CPU with open3d's
RaycastingScene.

- The mesh (metres, z up, as YCB's) stands on a table plane z = 0 with a random yaw and a
  small random offset per capture (seeded).
- The camera circles it at `distance` and `elevation_deg`, looking at the object's centre,
  over `sweep_deg` (the paper's 90 and 180 degrees) in `n_views` views; 640 x 480 with a
  Bumblebee2-like focal length (3.8 mm lens, 66 deg HFOV -> f = 493 px).
- Depth: ray-cast z-depth plus Kinect-style noise sigma(z) = a + b (z - 0.4)^2, random holes,
  holes at depth discontinuities and no reading beyond `max_range` (the defaults were measured
  on rgbd_tabletop: see `calibrate_noise`).
- Intensity: Lambertian shading from the hit normals times a procedural texture fixed to
  world coordinates (so it moves with the surface and SIFT finds real correspondences).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from perception.errors import GraspkitError


@dataclass
class CaptureConfig:
    width: int = 640
    height: int = 480
    focal_px: float = 493.0
    distance: float = 0.5  # camera to object centre (m)
    elevation_deg: float = 35.0
    sweep_deg: float = 90.0
    n_views: int = 5
    depth_noise_a: float = 0.0014  # metres; 1.5 mm at 0.56 m as measured on rgbd_tabletop
    depth_noise_b: float = 0.0019  # metres per m^2
    hole_fraction: float = 0.05
    edge_holes: float = 0.01  # metres of depth jump that punches a hole at a discontinuity
    max_range: float = 1.0
    max_yaw_deg: float = 180.0
    max_offset: float = 0.02
    texture_scale: float = 40.0  # texture cells per metre

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.focal_px, 0, (self.width - 1) / 2], [0, self.focal_px, (self.height - 1) / 2], [0, 0, 1.0]])


@dataclass
class Capture:
    depth: list[np.ndarray]  # per view HxW float32 metres, NaN = no reading
    intensity: list[np.ndarray]  # per view HxW uint8
    object_mask: list[np.ndarray]  # per view HxW bool (ground truth, for evaluation only)
    T_world_camera: list[np.ndarray]  # per view 4x4 (camera-to-world), ground truth
    K: np.ndarray
    object_pose: np.ndarray = field(default_factory=lambda: np.eye(4))  # mesh-to-world


def load_mesh(path: str | Path):
    import open3d as o3d

    path = Path(path)
    if not path.is_file():
        raise GraspkitError(f"mesh not found: {path}")
    mesh = o3d.io.read_triangle_mesh(str(path))
    if len(mesh.triangles) == 0:
        raise GraspkitError(f"{path}: mesh has no faces (a point cloud or an unreadable file)")
    v = np.asarray(mesh.vertices)
    if not np.isfinite(v).all():
        raise GraspkitError(f"{path}: mesh has non-finite vertices")
    return mesh


def look_at(eye: np.ndarray, target: np.ndarray, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Camera-to-world 4x4 for a camera at `eye` looking at `target` (x right, y down, z forward)."""
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, np.asarray(up, float))
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, y, z])
    T[:3, 3] = eye
    return T


def _value_noise(p: np.ndarray, scale: float, seed: int) -> np.ndarray:
    """Deterministic texture in [0, 1] from 3D points: hashed lattice values, two octaves.

    Ray-cast hit points carry float32 jitter (±6e-8 m), and which way it goes depends on the
    CPU's code path. A surface on a lattice plane (the table top at z = 0, the floor) would get
    salt-and-pepper texture that changes between machines, and with it the SIFT matches of a
    capture; coordinates are rounded to 1e-4 cell before the floor, which absorbs the jitter."""
    out = np.zeros(len(p))
    for octave, weight in ((1.0, 0.65), (3.1, 0.35)):
        cell = np.floor(np.round(p * scale * octave, 4)).astype(np.int64)
        h = (cell[:, 0] * 73856093) ^ (cell[:, 1] * 19349663) ^ (cell[:, 2] * 83492791) ^ (seed * 2654435761)
        out += weight * ((h % 1000003) / 1000003.0)
    return out


def render_capture(mesh, cfg: CaptureConfig, seed: int = 0) -> Capture:
    import open3d as o3d

    rng = np.random.default_rng(seed)
    v = np.asarray(mesh.vertices)
    yaw = np.radians(rng.uniform(-cfg.max_yaw_deg, cfg.max_yaw_deg))
    R = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1.0]])
    pose = np.eye(4)
    pose[:3, :3] = R
    moved = v @ R.T
    pose[:3, 3] = [*rng.uniform(-cfg.max_offset, cfg.max_offset, 2), -moved[:, 2].min()]
    verts = moved + pose[:3, 3]

    scene = o3d.t.geometry.RaycastingScene()
    obj = o3d.t.geometry.TriangleMesh()
    obj.vertex.positions = o3d.core.Tensor(verts.astype(np.float32))
    obj.triangle.indices = o3d.core.Tensor(np.asarray(mesh.triangles).astype(np.int32))
    object_id = scene.add_triangles(obj)
    s = 1.0  # a 2 m x 2 m table top
    table = o3d.t.geometry.TriangleMesh()
    table.vertex.positions = o3d.core.Tensor(np.array([[-s, -s, 0], [s, -s, 0], [s, s, 0], [-s, s, 0]], np.float32))
    table.triangle.indices = o3d.core.Tensor(np.array([[0, 1, 2], [0, 2, 3]], np.int32))
    scene.add_triangles(table)

    centre = verts.mean(axis=0)
    centre[2] = (verts[:, 2].max()) / 2
    az0 = rng.uniform(0, 2 * np.pi)
    el = np.radians(cfg.elevation_deg)
    K = cfg.K
    # open3d casts pixel u through u + 0.5; OpenCV (and backproject) put pixel u's centre at u
    K_rays = K.copy()
    K_rays[0, 2] += 0.5
    K_rays[1, 2] += 0.5
    out = Capture([], [], [], [], K, pose)
    for k in range(cfg.n_views):
        az = az0 + (np.radians(cfg.sweep_deg) * k / max(cfg.n_views - 1, 1))
        eye = centre + cfg.distance * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        T = look_at(eye, centre)
        rays = scene.create_rays_pinhole(o3d.core.Tensor(K_rays), o3d.core.Tensor(np.linalg.inv(T)), cfg.width, cfg.height)
        hit = scene.cast_rays(rays)
        t = hit["t_hit"].numpy()
        normals = hit["primitive_normals"].numpy()
        ids = hit["geometry_ids"].numpy()
        r = rays.numpy()
        valid = np.isfinite(t)
        points = r[..., :3] + r[..., 3:] * np.where(valid, t, 0)[..., None]
        # z-depth: the ray directions have unit camera-z component (create_rays_pinhole)
        depth = np.where(valid, t, np.nan).astype(np.float32)
        view_dir = r[..., 3:] / np.linalg.norm(r[..., 3:], axis=-1, keepdims=True)
        shade = np.clip(np.abs((normals * view_dir).sum(-1)), 0, 1)
        tex = np.zeros(t.shape)
        flat = valid.ravel()
        tex.ravel()[flat] = _value_noise(points.reshape(-1, 3)[flat], cfg.texture_scale, 1 + (ids.ravel()[flat] == object_id))
        intensity = np.where(valid, 40 + 200 * (0.35 + 0.65 * shade) * (0.45 + 0.55 * tex), 0)
        intensity = np.clip(intensity + rng.normal(0, 2.0, t.shape), 0, 255).astype(np.uint8)
        depth = _sensor(depth, cfg, rng)
        out.depth.append(depth)
        out.intensity.append(intensity)
        out.object_mask.append(valid & (ids == object_id))
        out.T_world_camera.append(T)
    return out


def _sensor(depth: np.ndarray, cfg: CaptureConfig, rng) -> np.ndarray:
    d = depth.copy()
    with np.errstate(invalid="ignore"):
        d[d > cfg.max_range] = np.nan
    sigma = cfg.depth_noise_a + cfg.depth_noise_b * np.square(np.nan_to_num(d, nan=0.4) - 0.4)
    d = d + rng.normal(0, 1, d.shape) * sigma
    if cfg.edge_holes > 0:
        gy, gx = np.abs(np.diff(d, axis=0, prepend=d[:1])), np.abs(np.diff(d, axis=1, prepend=d[:, :1]))
        with np.errstate(invalid="ignore"):
            d[(gx > cfg.edge_holes) | (gy > cfg.edge_holes)] = np.nan
    if cfg.hole_fraction > 0:
        d[rng.random(d.shape) < cfg.hole_fraction] = np.nan
    return d.astype(np.float32)


def calibrate_noise(paths) -> dict:
    """Depth noise of real captures: RANSAC-fit the table plane and report the residual std of
    the inliers within 2 cm, their mean depth, and the hole fraction within sensor range."""
    from perception.cloud_segmentation import SegmentationConfig, table_plane
    from perception.geometry import backproject

    rows = []
    for p in paths:
        with np.load(p, allow_pickle=False) as c:
            depth, K = c["depth"], c["K"]
        pts = backproject(depth, K)
        valid = np.isfinite(pts[..., 2])
        plane = table_plane(pts[valid], SegmentationConfig(plane_distance=0.01, plane_iterations=300))
        res = pts[valid] @ plane[:3] + plane[3]
        near = np.abs(res) < 0.02
        rows.append((float(np.std(res[near])), float(pts[valid][near][:, 2].mean()),
                     float(np.isnan(depth[depth.shape[0] // 2:]).mean())))
    a = np.array(rows)
    return {"table_residual_std_m": float(a[:, 0].mean()), "table_depth_m": float(a[:, 1].mean()),
            "lower_half_hole_fraction": float(a[:, 2].mean())}
