"""The benchmark's RGB-D camera: the world's objects at their PyBullet poses, ray-cast with
open3d as the project's other renderers (perception/render.py, perception/clutter.py), with
the calibrated sensor noise or GIGA's "dex" noise.

Placements: `overhead` (straight down from `overhead_height` over the workspace centre, for
the top-down planners) and `side` (GIGA's single side view: on a sphere of `side_radius`
around the workspace centre at polar angle `side_theta_deg`, a random azimuth per view).
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass

import numpy as np

from perception.render import CaptureConfig, _sensor, look_at
from sim.config import CameraConfig


@dataclass
class Observation:
    rgb: np.ndarray  # HxWx3 uint8
    depth: np.ndarray  # HxW float32 metres (z-depth), NaN = no reading
    K: np.ndarray  # 3x3
    T_world_camera: np.ndarray  # 4x4 camera-to-world (x right, y down, z forward)
    labels: np.ndarray  # HxW int32: the PyBullet uid of the object seen, 0 = table / nothing (ground truth)


def intrinsics(cfg: CameraConfig) -> np.ndarray:
    return np.array([[cfg.fx, 0, (cfg.width - 1) / 2], [0, cfg.fy, (cfg.height - 1) / 2], [0, 0, 1.0]])


def camera_pose(cfg: CameraConfig, view: str, rng=None) -> np.ndarray:
    from perception.errors import GraspkitError

    if view == "overhead":
        return look_at(np.array([0.0, 0.0, cfg.overhead_height]), np.zeros(3), up=(0.0, 1.0, 0.0))
    if view == "side":
        phi = (rng or np.random.default_rng()).uniform(0, 2 * np.pi)
        th = np.radians(cfg.side_theta_deg)
        eye = cfg.side_radius * np.array([np.sin(th) * np.cos(phi), np.sin(th) * np.sin(phi), np.cos(th)])
        return look_at(eye, np.zeros(3))
    raise GraspkitError(f"unknown camera view '{view}' (overhead or side)")


def object_colour(name: str) -> np.ndarray:
    """A fixed colour per mesh (from its name), so an object looks the same in every scene."""
    h = zlib.crc32(name.encode())
    return np.array([(h >> s) & 0xFF for s in (0, 8, 16)]) / 255.0 * 0.8 + 0.15


def dex_noise(depth: np.ndarray, rng) -> np.ndarray:
    """GIGA's "dex" depth noise (after Dex-Net): one multiplicative Gamma(1000, 1/1000) factor
    per image, plus a spatially correlated Gaussian field (sigma up to 2 mm on a grid 12-20 x
    coarser, upsampled bicubically) on the valid pixels."""
    import cv2

    d = depth * rng.gamma(1000.0, 1.0 / 1000.0)
    h, w = d.shape
    factor = rng.uniform(12, 20)
    gh, gw = max(int(h / factor), 2), max(int(w / factor), 2)
    field = rng.normal(0, rng.uniform(0.0, 0.002), (gh, gw)).astype(np.float32)
    field = cv2.resize(field, (w, h), interpolation=cv2.INTER_CUBIC)
    valid = np.isfinite(d)
    d[valid] += field[valid]
    return d.astype(np.float32)


def render(posed: list[tuple[int, str, np.ndarray, np.ndarray]], cfg: CameraConfig, T_world_camera: np.ndarray,
           rng, table_half: float = 0.5, extra: list | None = None, table_colour=None,
           sensor: str | None = None) -> Observation:
    """One RGB-D view of `posed` objects ((uid, name, world vertices, triangles), see
    World.posed_meshes) on the table top z = 0 (a `2 table_half` square, 5 cm thick). For
    randomized renders: `extra` meshes ((vertices, triangles): distractors, seen but not
    simulated), a `table_colour` and a `sensor` model of perception/sensors.py instead of
    `cfg.noise`."""
    import open3d as o3d

    from perception.clutter import _box, add_mesh, cast_rgbd

    scene = o3d.t.geometry.RaycastingScene()
    geom_to_uid, palette = {}, {}
    for uid, name, v, f in posed:
        g = add_mesh(scene, v, f)
        geom_to_uid[g] = uid
        palette[g] = object_colour(name)
    table = add_mesh(scene, *_box((-table_half, -table_half, -0.05), (table_half, table_half, 0.0)))
    palette[table] = np.array([0.75, 0.55, 0.35] if table_colour is None else table_colour)  # default: the clutter tables' wood
    for v, f in extra or []:
        palette[add_mesh(scene, v, f)] = np.array([0.6, 0.6, 0.62])
    K = intrinsics(cfg)
    rgb, depth, geom = cast_rgbd(scene, K, T_world_camera, cfg.width, cfg.height, palette, rng, texture_scale=40.0)
    labels = np.zeros(geom.shape, np.int32)
    for g, uid in geom_to_uid.items():
        labels[np.isfinite(depth) & (geom == g)] = uid
    if sensor is not None:
        from perception.sensors import sense

        depth = sense(depth, sensor, float(K[0, 0]), rng, lambda d, g: _sensor(d, CaptureConfig(max_range=1.5), g))
    elif cfg.noise == "calibrated":
        depth = _sensor(depth, CaptureConfig(max_range=1.5), rng)
    elif cfg.noise == "dex":
        depth = dex_noise(depth, rng)
    return Observation(rgb, depth, K, np.asarray(T_world_camera, float), labels)
