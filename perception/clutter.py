"""Rendered cluttered tables with exact instance labels: real YCB meshes on a finite table, seen
from a robot's overhead RGB-D camera with the project's calibrated sensor noise
(perception/render.py). No labelled real clutter ships here; this is the nearest real thing.

A scene: a table top (`table_size`, z = 0) standing `table_height` above the floor; 3-10 objects
upright or lying down (`lying`), some placed against another (`touching`), some at the table's
edge; a distractor at the image border (a wall beyond the table, or a gripper-like box hanging
above the table's edge), which is not an object. Ground truth: an instance label image
(0 = table, floor and distractors; k = the k-th object).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from perception.render import CaptureConfig, _sensor, _value_noise, load_mesh, look_at


@dataclass
class ClutterConfig:
    min_objects: int = 3
    max_objects: int = 10
    table_size: tuple = (0.9, 0.7)  # metres, x by y
    table_height: float = 0.7  # table top above the floor
    lying: float = 0.3  # share of objects laid on their side
    touching: float = 0.4  # share of objects placed against an earlier one
    edge: float = 0.15  # share of objects placed at the table's edge
    camera_height: float = 0.75  # above the table top
    camera_tilt_deg: float = 20.0  # from straight down
    distractor: str = "random"  # random | wall | gripper | none
    capture: CaptureConfig = field(default_factory=lambda: CaptureConfig(max_range=2.0))
    randomize: "RandomizeConfig | None" = None  # domain randomization (None: the calibrated renderer above)
    flat_long: float = 0.0  # share of objects drawn from the flat and long families (FLAT_LONG), lying against another


@dataclass
class RandomizeConfig:
    """Randomized rendering, drawn per scene from its own random stream (so that the objects'
    placement is the scene seed's, whatever is randomized). Each range is (low, high)."""

    sensors: tuple = ("calibrated", "structured_light", "active_stereo")  # perception/sensors.py, one per scene
    distractors: tuple = ("wall", "gripper", "hanging", "shelf", "bin", "kuka", "franka")  # one or two per scene
    camera_height: tuple = (0.55, 1.0)  # m above the table top
    camera_tilt_deg: tuple = (0.0, 35.0)
    focal_px: tuple = (450.0, 620.0)
    table_colour: bool = True  # a random table colour and texture scale (else the wood)
    texture_scale: tuple = (10.0, 80.0)  # texture cells per metre
    light: bool = True  # a random light direction and ambient share (else a headlight)
    banded: float = 0.3  # share of objects painted in 2-4 colour bands across their long axis (a labelled bottle)


@dataclass
class ClutterScene:
    rgb: np.ndarray  # HxWx3 uint8
    depth: np.ndarray  # HxW float32 metres, NaN = no reading
    K: np.ndarray
    labels: np.ndarray  # HxW int32: 0 = not an object, k = objects[k - 1]
    objects: list[str]
    T_world_camera: np.ndarray
    # what each pixel shows (SURFACES), and each object's height as placed (m), for failure counts
    surface: np.ndarray | None = None
    heights: list[float] | None = None


SURFACES = {"none": 0, "table": 1, "object": 2, "floor": 3, "structure": 4, "robot": 5}
ROBOT_DISTRACTORS = ("gripper", "hanging", "kuka", "franka")  # hang over the table; the rest stand beyond it


def _rotation(yaw: float, lying: bool, rng) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    if not lying:
        return Rz
    a = np.pi / 2 * (1 if rng.random() < 0.5 else -1)
    Rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    return Rz @ Rx


def _box(lo, hi) -> tuple[np.ndarray, np.ndarray]:
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    v = np.array([[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                  [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]], np.float32)
    f = np.array([[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4],
                  [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]], np.int32)
    return v, f


# YCB families that lie flat or long on a table: plate, cutlery, spatula, banana, scissors, marker,
# wrench, screwdrivers, hammer (the segmenters split them along their length or miss them)
FLAT_LONG = ("011", "029", "030", "031", "032", "033", "037", "040", "042", "043", "044", "048")


def place_objects(meshes: dict, cfg: ClutterConfig, rng, seed: int = 0) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(name, world vertices, triangles) per placed object: resting on the table, footprints
    (axis-aligned in x, y) apart, or against an earlier object (1-4 mm gap) for `touching`.
    With `flat_long`, that share of the objects (drawn from the scene's second stream, so the
    others are as without it) are flat or long ones in their resting pose, against another."""
    names = sorted(meshes)
    n = int(rng.integers(cfg.min_objects, cfg.max_objects + 1))
    hx, hy = cfg.table_size[0] / 2, cfg.table_size[1] / 2
    placed, boxes = [], []
    chosen = [str(name) for name in rng.choice(names, size=n, replace=len(names) < n)]
    flat = [name for name in names if name.split("_")[0] in FLAT_LONG]
    forced = set()
    if cfg.flat_long > 0 and flat:
        extra = np.random.default_rng([seed, 2])
        for i in range(n):
            if extra.random() < cfg.flat_long:
                chosen[i] = str(extra.choice(flat))
                forced.add(i)
    for i, name in enumerate(chosen):
        v = np.asarray(meshes[name].vertices)
        yaw = rng.uniform(-np.pi, np.pi)
        lying = rng.random() < cfg.lying and i not in forced  # drawn for every object: the same stream
        R = _rotation(yaw, lying, rng)
        w = v @ R.T
        w[:, :2] -= (w[:, :2].min(0) + w[:, :2].max(0)) / 2
        w[:, 2] -= w[:, 2].min()
        half = (w[:, :2].max(0) - w[:, :2].min(0)) / 2
        if (half > [hx * 0.8, hy * 0.8]).any():
            continue
        for _ in range(60):
            if boxes and (rng.random() < cfg.touching or i in forced):  # against an earlier object, on one side
                bx0, by0, bx1, by1 = boxes[int(rng.integers(len(boxes)))]
                gap = rng.uniform(0.001, 0.004)
                side = int(rng.integers(4))
                if side < 2:
                    cx = bx1 + gap + half[0] if side == 0 else bx0 - gap - half[0]
                    cy = rng.uniform(by0, by1)
                else:
                    cy = by1 + gap + half[1] if side == 2 else by0 - gap - half[1]
                    cx = rng.uniform(bx0, bx1)
            elif rng.random() < cfg.edge:  # overhanging the edge by up to a quarter of its size
                cx, cy = rng.uniform(-hx, hx), rng.choice([-1, 1]) * (hy - half[1] * rng.uniform(0.5, 1.0))
            else:
                cx, cy = rng.uniform(-hx + half[0], hx - half[0]), rng.uniform(-hy + half[1], hy - half[1])
            box = (cx - half[0], cy - half[1], cx + half[0], cy + half[1])
            inside = abs(cx) + half[0] * 0.5 <= hx and abs(cy) + half[1] * 0.5 <= hy  # its centre half on the table
            free = all(box[0] >= b[2] or box[2] <= b[0] or box[1] >= b[3] or box[3] <= b[1] for b in boxes)
            if inside and free:
                boxes.append(box)
                placed.append((str(name), (w + [cx, cy, 0]).astype(np.float32), np.asarray(meshes[name].triangles, np.int32)))
                break
    return placed


def add_mesh(scene, vertices, triangles) -> int:
    """Add a triangle mesh to an open3d RaycastingScene; its geometry id."""
    import open3d as o3d

    m = o3d.t.geometry.TriangleMesh()
    m.vertex.positions = o3d.core.Tensor(np.asarray(vertices, np.float32))
    m.triangle.indices = o3d.core.Tensor(np.asarray(triangles, np.int32))
    return int(scene.add_triangles(m))


@dataclass
class FaceColours:
    """A mesh painted per triangle (a CAD export's face colours)."""

    colours: np.ndarray  # F x 3 in [0, 1], one per triangle of the geometry


@dataclass
class Bands:
    """An object painted in colour bands: the band of a surface point is its offset from `origin`
    along `axis`, in `width`s, modulo the number of colours."""

    colours: np.ndarray  # k x 3 in [0, 1]
    axis: np.ndarray  # unit vector (world)
    origin: np.ndarray
    width: float  # m


def bands(vertices: np.ndarray, rng) -> Bands:
    """2-4 colours in bands across the long axis of `vertices` (its first principal axis), each
    band a fifth to a half of the object's length (a bottle's cap, label and base)."""
    centre = vertices.mean(0)
    axis = np.linalg.svd(vertices - centre, full_matrices=False)[2][0]
    length = float(np.ptp((vertices - centre) @ axis))
    k = int(rng.integers(2, 5))
    return Bands(rng.uniform(0.1, 0.95, (k, 3)), axis, centre, max(length * rng.uniform(0.2, 0.5), 0.01))


def cast_rgbd(scene, K: np.ndarray, T_world_camera: np.ndarray, width: int, height: int, palette: dict, rng,
              texture_scale: float, light=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Ray-cast one pinhole view: (RGB uint8 with Lambertian shading x the world-fixed texture x
    each geometry's palette colour (one RGB, k of them painted in patches, `Bands` or `FaceColours`), plus 2 grey levels of noise; z-depth, NaN where no hit;
    geometry id per pixel). Shading is a headlight, or with `light` = (unit direction towards
    the light, ambient share) a directional light."""
    import open3d as o3d

    K_rays = np.asarray(K, float).copy()
    K_rays[:2, 2] += 0.5  # open3d casts pixel u through u + 0.5
    rays = scene.create_rays_pinhole(o3d.core.Tensor(K_rays), o3d.core.Tensor(np.linalg.inv(T_world_camera)), width, height)
    hit = scene.cast_rays(rays)
    t, geom = hit["t_hit"].numpy(), hit["geometry_ids"].numpy()
    r = rays.numpy()
    valid = np.isfinite(t)
    points = r[..., :3] + r[..., 3:] * np.where(valid, t, 0)[..., None]
    view = r[..., 3:] / np.linalg.norm(r[..., 3:], axis=-1, keepdims=True)
    normals = hit["primitive_normals"].numpy()
    shade = np.clip(np.abs((normals * view).sum(-1)), 0, 1)
    if light is not None:
        direction, ambient = light
        shade = ambient + (1 - ambient) * np.clip(np.abs(normals @ np.asarray(direction, np.float32)), 0, 1)
    tex = np.zeros(t.shape)
    flat = valid.ravel()
    tex.ravel()[flat] = _value_noise(points.reshape(-1, 3)[flat], texture_scale, 1 + geom.ravel()[flat] % 7)
    colour = np.zeros(t.shape + (3,))
    prim = hit["primitive_ids"].numpy()
    for g, c in palette.items():
        if isinstance(c, FaceColours):
            on = valid & (geom == g)
            colour[on] = np.asarray(c.colours, float)[prim[on]]
            continue
        if isinstance(c, Bands):  # bands across the object's long axis, each `width` wide
            on = valid & (geom == g)
            band = np.floor((points[on] - c.origin) @ c.axis / c.width).astype(int) % len(c.colours)
            colour[on] = np.asarray(c.colours, float)[band]
            continue
        c = np.asarray(c, float)
        if c.ndim == 1:
            colour[geom == g] = c
            continue
        # k colours: painted in patches (about 4 cm) by a coarse value-noise field of the surface
        on = valid & (geom == g)
        patch = _value_noise(points[on], 25.0, 11 + g % 5)
        colour[on] = c[np.minimum((patch / 1.0001 * len(c)).astype(int), len(c) - 1)]
    light = (0.35 + 0.65 * shade) * (0.55 + 0.45 * tex)
    rgb = np.clip(255 * colour * light[..., None] + rng.normal(0, 2.0, colour.shape), 0, 255)
    rgb[~valid] = 0
    # z-depth: the ray directions have unit camera-z component (create_rays_pinhole)
    return rgb.astype(np.uint8), np.where(valid, t, np.nan).astype(np.float32), geom


def render_clutter(meshes: dict, cfg: ClutterConfig = ClutterConfig(), seed: int = 0) -> ClutterScene:
    """One scene from `meshes` (name -> open3d TriangleMesh, metres, z up)."""
    import open3d as o3d

    rng = np.random.default_rng(seed)
    scene = o3d.t.geometry.RaycastingScene()

    def add(v, f) -> int:
        return add_mesh(scene, v, f)

    objects = place_objects(meshes, cfg, rng, seed)
    ids = [add(v, f) for _, v, f in objects]
    hx, hy = cfg.table_size[0] / 2, cfg.table_size[1] / 2
    table = add(*_box((-hx, -hy, -0.03), (hx, hy, 0.0)))
    floor = add(*_box((-4, -4, -cfg.table_height - 0.01), (4, 4, -cfg.table_height)))
    kind = cfg.distractor if cfg.distractor != "random" else str(rng.choice(["wall", "gripper"]))
    rr = cfg.randomize
    rnd = np.random.default_rng([seed, 1]) if rr is not None else None  # the randomization's own stream
    kinds = [kind]
    if rr is not None:  # one or two distractors of the randomized kinds instead
        n = min(int(rnd.integers(1, 3)), len(rr.distractors))
        kinds = [str(k) for k in rnd.choice(list(rr.distractors), size=n, replace=False)]
    distractors, robot = [], []
    for kind in kinds:
        added = [add(v, f) for v, f in distractor_meshes(kind, hx, hy, cfg.table_height, rnd if rr else rng)]
        distractors += added
        robot += added if kind in ROBOT_DISTRACTORS else []

    cap = cfg.capture
    height, tilt_deg, K = cfg.camera_height, cfg.camera_tilt_deg, cap.K
    if rr is not None:
        height, tilt_deg = rnd.uniform(*rr.camera_height), rnd.uniform(*rr.camera_tilt_deg)
        focal = rnd.uniform(*rr.focal_px)
        K = np.array([[focal, 0, (cap.width - 1) / 2], [0, focal, (cap.height - 1) / 2], [0, 0, 1.0]])
    tilt = np.radians(tilt_deg)
    eye = np.array([0.0, -height * np.tan(tilt), height])
    T = look_at(eye, np.array([0.0, 0.0, 0.0]), up=(0.0, 1.0, 0.0))
    # colour per surface: wood table, grey floor and distractors, a random colour per object
    palette = {table: (0.75, 0.55, 0.35), floor: (0.35, 0.35, 0.38), **{d: (0.6, 0.6, 0.62) for d in distractors}}
    palette.update({i: tuple(rng.uniform(0.15, 0.95, 3)) for i in ids})
    texture, light = cap.texture_scale, None
    if rr is not None and rr.banded > 0:  # from the scene's third stream: everything else as without bands
        paint = np.random.default_rng([seed, 3])
        for i, (_, v, _) in zip(ids, objects):
            if paint.random() < rr.banded:
                palette[i] = bands(v, paint)
    if rr is not None:
        if rr.table_colour:
            palette[table] = tuple(rnd.uniform(0.1, 0.95, 3))
            texture = rnd.uniform(*rr.texture_scale)
        if rr.light:
            direction = rnd.normal(size=3)
            direction[2] = abs(direction[2]) + 0.5  # from above the table
            light = (direction / np.linalg.norm(direction), rnd.uniform(0.2, 0.6))
    rgb, t, geom = cast_rgbd(scene, K, T, cap.width, cap.height, palette, rng, texture, light)
    valid = np.isfinite(t)
    labels = np.zeros(t.shape, np.int32)
    for k, i in enumerate(ids, start=1):
        labels[valid & (geom == i)] = k
    raw = np.where(valid, t, np.nan).astype(np.float32)
    surface = np.zeros(t.shape, np.uint8)
    surface[valid & (geom == table)] = SURFACES["table"]
    surface[labels > 0] = SURFACES["object"]
    surface[valid & (geom == floor)] = SURFACES["floor"]
    surface[valid & np.isin(geom, distractors)] = SURFACES["structure"]
    surface[valid & np.isin(geom, robot)] = SURFACES["robot"]
    if rr is None:
        depth = _sensor(raw, cap, rng)
    else:
        from perception.sensors import sense

        depth = sense(raw, str(rnd.choice(list(rr.sensors))), float(K[0, 0]), rnd, lambda d, g: _sensor(d, cap, g))
    return ClutterScene(rgb.astype(np.uint8), depth, K, labels, [n for n, _, _ in objects], T, surface,
                        [float(v[:, 2].max()) for _, v, _ in objects])


def distractor_meshes(kind: str, hx: float, hy: float, table_height: float, rng) -> list[tuple[np.ndarray, np.ndarray]]:
    """What is not an object: (vertices, triangles) of one distractor around a table of half
    sides hx, hy (top at z = 0, floor at -table_height)."""
    if kind == "none":
        return []
    if kind == "wall":  # a bin or room wall standing on the floor beyond the table's far edge
        return [_box((-1.5, hy + 0.1, -table_height), (1.5, hy + 0.15, 0.25))]
    if kind == "gripper":  # a gripper-like box hanging above the table's near edge
        x = rng.uniform(-hx * 0.6, hx * 0.6)
        return [_box((x - 0.04, -hy - 0.05, 0.12), (x + 0.04, -hy + 0.08, 0.30))]
    if kind == "hanging":  # a two-finger gripper on its forearm, in from any table edge, 2-20 cm over the table
        return hanging_gripper(hx, hy, rng)
    if kind == "shelf":  # shelves beyond the far edge, boards and sides, with things on them
        y0, depth, out = hy + 0.05, 0.3, []
        for z in (-0.05, 0.2, 0.45):
            out.append(_box((-0.8, y0, z), (0.8, y0 + depth, z + 0.02)))
            for _ in range(int(rng.integers(2, 6))):
                x, w, h = rng.uniform(-0.7, 0.7), rng.uniform(0.04, 0.15), rng.uniform(0.05, 0.2)
                out.append(_box((x - w / 2, y0 + 0.05, z + 0.02), (x + w / 2, y0 + 0.05 + w, z + 0.02 + h)))
        out += [_box((s * 0.8, y0, -table_height), (s * 0.8 + 0.02 * s, y0 + depth, 0.7)) for s in (-1, 1)]
        return out
    if kind == "bin":  # an open bin on the floor beside the table, its rim above the table top
        x0 = rng.choice([-1, 1]) * (hx + 0.05)
        side, z1 = 0.35, rng.uniform(0.02, 0.12)
        lo_x, hi_x = (x0, x0 + side) if x0 > 0 else (x0 - side, x0)
        return [_box((lo_x, -side / 2, -table_height), (hi_x, -side / 2 + 0.01, z1)),
                _box((lo_x, side / 2 - 0.01, -table_height), (hi_x, side / 2, z1)),
                _box((lo_x, -side / 2, -table_height), (lo_x + 0.01, side / 2, z1)),
                _box((hi_x - 0.01, -side / 2, -table_height), (hi_x, side / 2, z1))]
    if kind in ("kuka", "franka"):  # an arm beyond the far edge, its hand over the table near that edge
        from perception.robots import posed_arm

        x = rng.uniform(-hx * 0.7, hx * 0.7)
        reach = [[-hx, hy - 0.3, 0.08], [hx, hy + 0.05, 0.5]]
        return posed_arm(kind, (x, hy + 0.3, -0.2), -np.pi / 2 + rng.uniform(-0.5, 0.5), rng, reach=reach)
    from perception.errors import GraspkitError

    raise GraspkitError(f"unknown distractor '{kind}' (none, wall, gripper, hanging, shelf, bin, kuka, franka)")


def hanging_gripper(hx: float, hy: float, rng, height: tuple = (0.02, 0.20), reach: tuple = (0.05, 0.20),
                    forearm: float = 0.45):
    """A parallel gripper (palm, two fingers pointing down) whose fingertips hang `height` over the
    table, `reach` in from a random one of its four edges, on a forearm that leaves the table over
    that edge (`forearm` m beyond it): what a robot's own hand looks like entering a capture."""
    side = int(rng.integers(4))
    along = rng.uniform(-0.6, 0.6)
    tip = rng.uniform(*height)
    into = rng.uniform(*reach)
    # in the frame of the near edge (u along it, w into the table, w = 0 at the edge), then turned
    half = (hx, hy) if side % 2 == 0 else (hy, hx)
    u0, w0 = along * half[0], into
    parts = [((u0 - 0.012, w0 - 0.04, tip), (u0 + 0.012, w0 - 0.03, tip + 0.045)),  # a finger
             ((u0 - 0.012, w0 + 0.03, tip), (u0 + 0.012, w0 + 0.04, tip + 0.045)),  # the other
             ((u0 - 0.03, w0 - 0.05, tip + 0.045), (u0 + 0.03, w0 + 0.05, tip + 0.11)),  # the palm
             ((u0 - 0.035, -forearm, tip + 0.11), (u0 + 0.035, w0 + 0.035, tip + 0.18))]  # the forearm, off the edge
    out = []
    for lo, hi in parts:
        v, f = _box(lo, hi)
        u, w, z = v[:, 0].copy(), v[:, 1].copy(), v[:, 2].copy()
        if side == 0:  # near edge (y = -hy)
            x, y = u, w - hy
        elif side == 1:  # right edge (x = hx)
            x, y = hx - w, u
        elif side == 2:  # far edge (y = hy)
            x, y = -u, hy - w
        else:  # left edge (x = -hx)
            x, y = w - hx, -u
        out.append((np.stack([x, y, z], 1).astype(np.float32), f))
    return out


def load_meshes(paths) -> dict:
    return {p.stem: load_mesh(p) for p in paths}


def mesh_split(names, test_every: int = 4) -> dict[str, list[str]]:
    """Train and test meshes by YCB object family (the id before the first '_', so the ten cups
    or six Lego bricks stay on one side): every `test_every`-th family in id order is a test
    family. Anything tuned (segmentation settings, thresholds) sees the train meshes only."""
    names = sorted(names)
    families = sorted({n.split("_")[0] for n in names})
    test = {f for i, f in enumerate(families) if i % test_every == test_every - 1}
    return {"train": [n for n in names if n.split("_")[0] not in test],
            "test": [n for n in names if n.split("_")[0] in test]}
