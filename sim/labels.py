"""Grasp labels from physics (the self-supervised data of VGN and Jacquard): random pile and
packed scenes of the train meshes, one randomized overhead RGB-D render each, top-down grasp
candidates sampled antipodally on the depth image, each executed from the same settled
state (PyBullet save / restore) and labelled by whether the hand lifts the object.

A dataset is a folder of shards (`shard_NNNNN.npz`, a fixed range of scene seeds each) and a
`manifest.json` (version, settings, meshes, and per shard its seeds, counts and seconds). A
shard is written whole and atomically and only then entered in the manifest, so an
interrupted generation resumes at the first missing shard and never duplicates one; machines
share the work by shard ranges.

Per scene a shard holds the RGB image, the sensor's depth (metres, NaN = no reading), K, the
camera pose, GG-CNN's per-pixel targets built from the successful grasps (quality, cos 2θ,
sin 2θ, width / `width_norm`), and per grasp: its scene, image centre, image angle, opening and
jaw in pixels, world pose, success and cause. The raw records are also a JSON line each in
`grasps.jsonl`.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import cv2
import numpy as np

from perception.cache import atomic_path, cache_lock
from perception.errors import GraspkitError
from sim.camera import camera_pose, render
from sim.config import SimConfig
from sim.gripper import CAUSES, Gripper
from sim.top_down import TopDown, valid_points, world_cloud
from sim.protocol import SensorInput
from sim.world import World

LABELS_VERSION = 1
MANIFEST = "manifest.json"


@dataclass
class LabelConfig:
    scenes_per_shard: int = 4
    candidates: int = 24  # grasps executed per scene, each from the same settled state
    kinds: tuple = ("pile", "packed")  # scene types, alternating by seed
    objects: tuple = (3, 6)  # objects per scene (inclusive range)
    sensors: tuple = ("calibrated", "structured_light")  # drawn per scene (perception/sensors.py)
    distractors: tuple = ("wall", "gripper", "bin", "kuka")  # seen beyond the workspace, not simulated
    distractor_share: float = 0.5  # share of scenes with one distractor
    table_colour: bool = True  # a random table colour per scene (else the wood)
    angle_jitter_deg: float = 10.0  # around the antipodal direction
    width_margin: float = 0.01  # m added to the antipodal span for the requested opening
    min_height: float = 0.01  # m: what stands this high above the table is an object pixel
    width_norm: float = 32.0  # the width map's scale (pixels), as the grasp2d data's
    tilt_deg: float = 0.0  # > 0: tilted approaches, up to this far from vertical about the closing axis
    tilt_share: float = 0.5  # share of the candidates tilted when tilt_deg > 0

    @classmethod
    def from_dict(cls, d: dict | None) -> "LabelConfig":
        d = dict(d or {})
        unknown = sorted(set(d) - {f for f in cls.__dataclass_fields__})
        if unknown:
            raise GraspkitError(f"unknown label setting(s) {unknown} (known: {', '.join(cls.__dataclass_fields__)})")
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})


@dataclass
class Candidate:
    grasp: object  # sim.protocol.Grasp
    centre_px: tuple[float, float]
    angle: float  # image angle of the closing direction (rad)
    width_px: float
    jaw_px: float


@dataclass
class SceneLabels:
    seed: int
    kind: str
    rgb: np.ndarray
    depth: np.ndarray
    K: np.ndarray
    T_world_camera: np.ndarray
    grasps: list[dict] = field(default_factory=list)


def _px(T_camera_world: np.ndarray, K: np.ndarray, p) -> np.ndarray:
    q = T_camera_world[:3, :3] @ np.asarray(p, float) + T_camera_world[:3, 3]
    return (K @ q)[:2] / q[2]


def antipodal(sensor: SensorInput, top_down: TopDown, n: int, rng, lc: LabelConfig, tilt_rng=None) -> list[Candidate]:
    """Up to `n` top-down grasps sampled antipodally on the depth image: a pixel on an object's
    outline (a step in the height map), the closing direction along its outward normal, the
    opposite contact where the line leaves the object within the hand's opening; the grasp at
    the midpoint, `width_margin` wider than the span, its depth from the cloud under the fingers.
    With `lc.tilt_deg` > 0, a `tilt_share` of them approach tilted about the closing axis (drawn
    from `tilt_rng`, so the sampled grasps themselves are those of tilt_deg = 0)."""
    cloud = world_cloud(sensor)
    height = np.nan_to_num(cloud[..., 2], nan=0.0).astype(np.float32)
    half = top_down.workspace / 2
    inside = (np.abs(np.nan_to_num(cloud[..., 0], nan=9)) <= half) & (np.abs(np.nan_to_num(cloud[..., 1], nan=9)) <= half)
    obj = inside & (height > lc.min_height)
    if obj.sum() < 20:
        return []
    smooth = cv2.GaussianBlur(height, (0, 0), 1.5)
    gx, gy = cv2.Sobel(smooth, cv2.CV_32F, 1, 0, ksize=3) / 8, cv2.Sobel(smooth, cv2.CV_32F, 0, 1, ksize=3) / 8
    step = np.hypot(gx, gy)
    edge = obj & (step > 0.004)  # > 4 mm of height per pixel: an object's outline or a step on it
    ys, xs = np.nonzero(edge)
    if not len(ys):
        return []
    pts = valid_points(sensor)
    T_cw = np.linalg.inv(sensor.T_world_camera)
    K = sensor.K
    h, w = obj.shape
    out, tries = [], 0
    while len(out) < n and tries < 20 * n:
        tries += 1
        i = int(rng.integers(len(ys)))
        y0, x0 = ys[i], xs[i]
        nrm = -np.array([gx[y0, x0], gy[y0, x0]])  # down the height: outward from the object
        nrm /= np.linalg.norm(nrm) + 1e-12
        a = np.arctan2(nrm[1], nrm[0]) + np.radians(rng.uniform(-lc.angle_jitter_deg, lc.angle_jitter_deg))
        d = np.array([np.cos(a), np.sin(a)])
        p0 = cloud[y0, x0]
        if not np.isfinite(p0).all():
            continue
        # walk inward (against d) through the object until it ends, within the opening
        far, entered = None, False
        for t in range(1, 200):
            x, y = int(round(x0 - d[0] * t)), int(round(y0 - d[1] * t))
            if not (0 <= x < w and 0 <= y < h):
                break
            p = cloud[y, x]
            if np.isfinite(p).all() and np.linalg.norm((p - p0)[:2]) > top_down.max_opening - lc.width_margin:
                break
            if obj[y, x]:
                entered = True
                far = (x, y)
            elif entered:
                break
        if far is None:
            continue
        p1 = cloud[far[1], far[0]]
        if not np.isfinite(p1).all():
            continue
        span = float(np.linalg.norm((p1 - p0)[:2]))
        if span < 0.005:
            continue
        centre = (p0 + p1) / 2
        centre[2] = max(p0[2], p1[2])
        g = top_down.grasp(centre, p1 - p0, span + lc.width_margin, 1.0, pts)
        if g is None or not top_down.in_workspace(g.T_world_grasp[:3, 3]):
            continue
        if lc.tilt_deg > 0 and tilt_rng is not None and tilt_rng.random() < lc.tilt_share:
            g = tilted(g, float(tilt_rng.uniform(-lc.tilt_deg, lc.tilt_deg)))
        c = _px(T_cw, K, g.T_world_grasp[:3, 3])
        e = _px(T_cw, K, g.T_world_grasp[:3, 3] + g.T_world_grasp[:3, 0] * 0.01) - c
        z = (T_cw[:3, :3] @ g.T_world_grasp[:3, 3] + T_cw[:3, 3])[2]
        out.append(Candidate(g, (float(c[0]), float(c[1])), float(np.arctan2(-e[1], e[0])),  # Cornell angles: y up
                             float(g.width * K[0, 0] / z), float(top_down.finger_width * K[0, 0] / z)))
    return out


def tilted(grasp, degrees: float):
    """The grasp with its approach turned `degrees` about its closing axis (x), same point and width."""
    from sim.protocol import Grasp

    a = np.radians(degrees)
    R = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    T = np.array(grasp.T_world_grasp, float)
    T[:3, :3] = T[:3, :3] @ R
    return Grasp(T, grasp.width, grasp.score)


def tilt_of(T_world_grasp) -> float:
    """Degrees between a grasp's approach (its z axis) and straight down."""
    return float(np.degrees(np.arccos(np.clip(-np.asarray(T_world_grasp)[2, 2], -1.0, 1.0))))


def label_scene(assets: dict, cfg: SimConfig, lc: LabelConfig, seed: int, top_down: TopDown | None = None) -> SceneLabels:
    """One scene: generate, settle, render once, sample candidates, execute each from the
    settled state, restore."""
    from perception.clutter import distractor_meshes

    top_down = top_down or TopDown(max_opening=cfg.gripper.max_opening, workspace=cfg.world.workspace)
    rng = np.random.default_rng([seed, 11])
    kind = lc.kinds[seed % len(lc.kinds)]
    names = sorted(assets)
    n = int(rng.integers(lc.objects[0], lc.objects[1] + 1))
    world = World(cfg)
    try:
        gripper = Gripper(world)
        world.generate(kind, assets, n, seed)
        extra = []
        if lc.distractors and rng.random() < lc.distractor_share:
            kind_d = str(rng.choice(list(lc.distractors)))
            extra = distractor_meshes(kind_d, cfg.world.workspace / 2 + 0.05, cfg.world.workspace / 2 + 0.05, 0.7, rng)
        colour = rng.uniform(0.1, 0.95, 3) if lc.table_colour else None
        sensor_model = str(rng.choice(list(lc.sensors)))
        obs = render(world.posed_meshes(), cfg.camera, camera_pose(cfg.camera, "overhead"), rng, extra=extra,
                     table_colour=colour, sensor=sensor_model)
        sensor = SensorInput(obs.rgb, obs.depth, obs.K, obs.T_world_camera)
        out = SceneLabels(seed, kind, obs.rgb, obs.depth, obs.K, obs.T_world_camera)
        state = world.save_state()
        tilt_rng = np.random.default_rng([seed, 13])  # its own stream: the candidates do not depend on tilting
        for c in antipodal(sensor, top_down, lc.candidates, rng, lc, tilt_rng):
            outcome = gripper.execute(c.grasp.T_world_grasp, c.grasp.width, remove=False)
            out.grasps.append({"seed": int(seed), "kind": kind, "sensor": sensor_model, "u": round(c.centre_px[0], 2),
                               "v": round(c.centre_px[1], 2), "angle": round(c.angle, 5), "width_px": round(c.width_px, 2),
                               "jaw_px": round(c.jaw_px, 2), "tilt_deg": round(tilt_of(c.grasp.T_world_grasp), 2),
                               **c.grasp.as_dict(), "success": bool(outcome.success),
                               "cause": outcome.cause, "object": outcome.object})
            world.restore_state(state)
        return out
    finally:
        world.close()


def targets(grasps: list[dict], shape: tuple[int, int], width_norm: float) -> np.ndarray:
    """GG-CNN's (4, H, W) maps from a scene's successful top-down grasps
    (perception.grasp2d.render_maps); tilted ones stay in the records, for 6-DoF planners."""
    from perception.grasp2d import grasp_to_rect, render_maps

    rects = np.array([grasp_to_rect(g["u"], g["v"], g["angle"], g["width_px"], g["jaw_px"]) for g in grasps
                      if g["success"] and g.get("tilt_deg", 0.0) < 1.0])
    return render_maps(rects.reshape(-1, 4, 2), shape, width_norm)


def _write_shard(path: Path, scenes: list[SceneLabels], lc: LabelConfig) -> None:
    grasps = [g for s in scenes for g in s.grasps]
    columns = ("u", "v", "angle", "width_px", "jaw_px")
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(
                fh, seeds=np.array([s.seed for s in scenes]), rgb=np.stack([s.rgb for s in scenes]),
                depth=np.stack([s.depth for s in scenes]).astype(np.float32), K=np.stack([s.K for s in scenes]),
                T_world_camera=np.stack([s.T_world_camera for s in scenes]),
                maps=np.stack([targets(s.grasps, s.depth.shape, lc.width_norm) for s in scenes]).astype(np.float16),
                grasp_scene=np.array([k for k, s in enumerate(scenes) for _ in s.grasps], np.int32),
                grasp_px=np.array([[g[c] for c in columns] for g in grasps], np.float32).reshape(-1, len(columns)),
                grasp_success=np.array([g["success"] for g in grasps], bool),
                grasp_tilt_deg=np.array([g.get("tilt_deg", 0.0) for g in grasps], np.float32),
                grasp_cause=np.array([CAUSES.index(g["cause"]) for g in grasps], np.int8))


def shard_seeds(shard: int, lc: LabelConfig, seed: int) -> list[int]:
    return [int(seed) * 1_000_000 + shard * lc.scenes_per_shard + k for k in range(lc.scenes_per_shard)]


def read_manifest(folder: Path) -> dict | None:
    path = Path(folder) / MANIFEST
    if not path.is_file():
        return None
    try:
        return json.loads(path.read_text())
    except ValueError as exc:
        raise GraspkitError(f"{path} is not valid JSON ({exc})") from None


def record_shard(folder: Path, header: dict, name: str, entry: dict, lines: list[dict],
                 lines_file: str | None = "grasps.jsonl") -> None:
    """Enter a written shard in the manifest (and its `lines` in `lines_file`), under the lock."""
    path = folder / MANIFEST
    with cache_lock(path):
        manifest = read_manifest(folder) or {**header, "shards": {}}
        if name in manifest["shards"]:
            return
        if lines_file is not None:
            with open(folder / lines_file, "a") as fh:
                fh.writelines(json.dumps({"shard": name, **g}) + "\n" for g in lines)
        manifest["shards"][name] = entry
        with atomic_path(path) as tmp:
            tmp.write_text(json.dumps(manifest, indent=1) + "\n")


def check_folder(folder: Path, header: dict, default_labels: dict) -> set[str]:
    """The shard names `folder`'s manifest holds; a folder made with other settings than `header`
    is refused (label settings added since it was made read as their defaults there)."""
    manifest = read_manifest(folder)
    if manifest is None:
        return set()
    mine = json.loads(json.dumps(header))
    theirs = {k: manifest.get(k) for k in header}
    if isinstance(theirs.get("labels"), dict):
        theirs["labels"] = {**json.loads(json.dumps(default_labels)), **theirs["labels"]}
    if isinstance(theirs.get("sim"), dict):  # sim settings added since read as their defaults there
        from dataclasses import asdict

        theirs["sim"] = json.loads(json.dumps(asdict(SimConfig.from_dict(theirs["sim"]))))
    if theirs != mine:
        diff = sorted(k for k in header if theirs.get(k) != mine[k])
        raise GraspkitError(f"{folder} holds grasp labels made with other settings ({', '.join(diff)}); "
                            "use another folder or the same settings")
    return set(manifest.get("shards", {}))


def _one_shard(folder: str, shard: int, mesh_dir: str, names: list[str], cfg_dict: dict, lc_dict: dict, seed: int,
               cache_dir: str, header: dict, top_down: dict) -> dict:
    from sim.objects import load_assets

    from perception.native import quiet_c_output

    cfg, lc = SimConfig.from_dict(cfg_dict), LabelConfig.from_dict(lc_dict)
    with quiet_c_output():
        assets = load_assets(Path(mesh_dir), names, cfg.objects, Path(cache_dir))
    started = time.perf_counter()
    with quiet_c_output():
        scenes = [label_scene(assets, cfg, lc, s, TopDown(**top_down)) for s in shard_seeds(shard, lc, seed)]
    seconds = time.perf_counter() - started
    name = f"shard_{shard:05d}.npz"
    _write_shard(Path(folder) / name, scenes, lc)
    grasps = [g for s in scenes for g in s.grasps]
    causes = {}
    for g in grasps:
        causes[g["cause"]] = causes.get(g["cause"], 0) + 1
    entry = {"seeds": shard_seeds(shard, lc, seed), "scenes": len(scenes), "grasps": len(grasps),
             "successes": int(sum(g["success"] for g in grasps)), "causes": causes, "seconds": round(seconds, 1)}
    record_shard(Path(folder), header, name, entry, grasps)
    return entry


def generate(folder: Path, shards: range, mesh_dir: Path, names: list[str], cfg: SimConfig, lc: LabelConfig,
             top_down: TopDown, seed: int = 0, n_jobs: int = 2, cache_dir: Path = Path(".cache/sim"),
             progress: bool = True) -> dict:
    """Write the shards of `shards` missing from `folder` (joblib over `n_jobs` processes);
    returns the manifest. A folder made with other settings is refused."""
    from joblib import Parallel, delayed
    from tqdm.auto import tqdm

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    header = {"version": LABELS_VERSION, "seed": int(seed), "labels": asdict(lc), "sim": asdict(cfg),
              "top_down": asdict(top_down), "meshes": sorted(names)}
    done = check_folder(folder, header, asdict(LabelConfig()))
    todo = [s for s in shards if f"shard_{s:05d}.npz" not in done or not (folder / f"shard_{s:05d}.npz").is_file()]
    jobs = (delayed(_one_shard)(str(folder), s, str(mesh_dir), list(names), asdict(cfg), asdict(lc), seed,
                                str(cache_dir), header, asdict(top_down)) for s in todo)
    for _ in tqdm(Parallel(n_jobs=n_jobs, return_as="generator_unordered")(jobs), total=len(todo), unit="shard",
                  desc="labelling grasps", disable=None if progress else True):
        pass
    return read_manifest(folder) or {**header, "shards": {}}
