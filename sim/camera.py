"""The benchmark's RGB-D camera: the world's objects at their PyBullet poses, ray-cast with
open3d as the project's other renderers (perception/render.py, perception/clutter.py), with
the calibrated sensor noise or GIGA's "dex" noise.

Placements: `overhead` (straight down from `overhead_height` over the workspace centre, for
the top-down planners), `side` (GIGA's single side view: on a sphere of `side_radius` around
the workspace centre at polar angle `side_theta_deg`; GIGA's azimuth is fixed, graspkit's strict
protocol draws one per view) and `edge` (the Edge Grasp Network's test view: r, theta and the
azimuth drawn per view, Gaussian depth noise).

Objects are textured, not flat: each mesh carries three colours in patches (a fixed pattern per
mesh name, as a printed package has), shaded and value-noise textured as the clutter renders.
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


VIEWS = ("overhead", "side", "edge")
VIEW_NOISE = {"overhead": "calibrated", "side": "dex", "edge": "gaussian"}  # camera.noise: auto


def _on_sphere(target_z: float, radius: float, theta: float, phi: float) -> np.ndarray:
    target = np.array([0.0, 0.0, target_z])
    eye = target + radius * np.array([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)])
    return look_at(eye, target)


def camera_pose(cfg: CameraConfig, view: str, rng=None) -> np.ndarray:
    from perception.errors import GraspkitError

    rng = rng or np.random.default_rng()
    if view == "overhead":
        return look_at(np.array([0.0, 0.0, cfg.overhead_height]), np.zeros(3), up=(0.0, 1.0, 0.0))
    if view == "side":
        phi = rng.uniform(0, 2 * np.pi) if cfg.side_azimuth_deg is None else np.radians(cfg.side_azimuth_deg)
        return _on_sphere(cfg.side_target_z, cfg.side_radius, np.radians(cfg.side_theta_deg), phi)
    if view == "edge":
        r = rng.uniform(*cfg.edge_radius)
        theta = np.radians(rng.uniform(*cfg.edge_theta_deg))
        return _on_sphere(cfg.edge_target_z, r, theta, rng.uniform(0.0, np.pi))
    raise GraspkitError(f"unknown camera view '{view}' ({', '.join(VIEWS)})")


def view_noise(cfg: CameraConfig, view: str) -> str:
    """The depth noise a view gets: camera.noise, or with `auto` the view's own (VIEW_NOISE)."""
    return VIEW_NOISE.get(view, "calibrated") if cfg.noise == "auto" else cfg.noise


def object_colours(name: str, k: int = 3) -> np.ndarray:
    """k fixed colours per mesh (from its name), so an object looks the same in every scene: the
    renderer paints them in patches (a package's print), so colour edges run inside objects too."""
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    return rng.uniform(0.12, 0.95, (k, 3))


def dex_noise(depth: np.ndarray, rng) -> np.ndarray:
    """GIGA's "dex" depth noise (`vgn/utils/misc.py` apply_dex_noise): the image times one
    Gamma(shape 1000, scale 0.001) factor; then with probability 0.5 a Gaussian field (sigma 5 mm)
    drawn on a grid 4 x coarser, resized bilinearly (skimage, order 1, mode constant) and added."""
    from skimage.transform import resize

    d = depth.astype(np.float64) * rng.gamma(1000.0, 0.001)
    if rng.random() < 0.5:
        h, w = d.shape
        field = rng.standard_normal((int(h / 4.0), int(w / 4.0))) * 0.005
        d = d + resize(field, (h, w), order=1, anti_aliasing=False, mode="constant")
    return d.astype(np.float32)


def gaussian_noise(depth: np.ndarray, sigma: float, rng) -> np.ndarray:
    """The Edge protocol's noise: i.i.d. Gaussian (sigma) on every reading (Edge adds it to the
    points of its cloud; here along each pixel's ray, the component that moves a surface)."""
    return (depth + rng.normal(0.0, sigma, depth.shape)).astype(np.float32)


def render(posed: list[tuple[int, str, np.ndarray, np.ndarray]], cfg: CameraConfig, T_world_camera: np.ndarray,
           rng, table_half: float = 0.5, extra: list | None = None, table_colour=None,
           sensor: str | None = None, noise: str | None = None, patches: bool = True) -> Observation:
    """One RGB-D view of `posed` objects ((uid, name, world vertices, triangles), see
    World.posed_meshes) on the table top z = 0 (a `2 table_half` square, 5 cm thick). For
    randomized renders: `extra` meshes ((vertices, triangles): distractors, seen but not
    simulated), a `table_colour` and a `sensor` model of perception/sensors.py instead of
    the depth `noise` (default: cfg.noise, `auto` read as calibrated; see view_noise). `patches`
    false: each mesh in its first colour only (a controlled input for geometry tests)."""
    import open3d as o3d

    from perception.clutter import _box, add_mesh, cast_rgbd

    scene = o3d.t.geometry.RaycastingScene()
    geom_to_uid, palette = {}, {}
    from perception.clutter import FaceColours

    for item in posed:  # (uid, name, vertices, triangles[, per-triangle RGB uint8: a tool's CAD colours])
        uid, name, v, f = item[:4]
        g = add_mesh(scene, v, f)
        geom_to_uid[g] = uid
        if len(item) > 4 and item[4] is not None:
            palette[g] = FaceColours(np.asarray(item[4], float) / 255.0)
        else:
            palette[g] = object_colours(name) if patches else object_colours(name)[0]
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
        return Observation(rgb, depth, K, np.asarray(T_world_camera, float), labels)
    noise = noise or (cfg.noise if cfg.noise != "auto" else "calibrated")
    if noise == "calibrated":
        depth = _sensor(depth, CaptureConfig(max_range=1.5), rng)
    elif noise == "dex":
        depth = dex_noise(depth, rng)
    elif noise == "gaussian":
        depth = gaussian_noise(depth, cfg.edge_sigma, rng)
    return Observation(rgb, depth, K, np.asarray(T_world_camera, float), labels)
