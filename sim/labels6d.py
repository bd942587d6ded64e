"""6-DoF grasp labels from physics, VGN's self-supervised recipe (Breyer et al. 2020, `generate_data.py`)
on VGN's train object sets, in graspkit's frame and on the benchmark's own world and hand.

Per scene (a seed): a pile or packed scene of up to 5 objects of `data/vgn_objects/<kind>/train`
(VGN's count: Poisson(4) + 1, at most 5), built by `sim.vgn.VGNWorld` exactly as the benchmark
builds its rounds, under the protocol the config carries (conf/experiment/labels6d.yaml:
vgn_checked, the real pre-grasp check); one depth view as a protocol sees it (GIGA's side view
with dex noise, its azimuth drawn per scene, or the Edge protocol's random view with Gaussian
noise, drawn per scene); candidates from the antipodal
sampler (sim/antipodal.py) at random surface points of that view's cloud: half the best
collision-free ones, half drawn uniformly from every candidate (collisions and poor contacts
included: the failures a net must learn to avoid) and moved along their approach by a random
depth (`depth_jitter`, VGN's depth draw: grasps too shallow or too deep); each executed by VGN's Panda hand from the
same settled state (PyBullet save / restore) and labelled with its cause.

A record is what a label needs to be rebuilt, and nothing large (about 45 bytes a grasp): per scene
its seed, kind, the objects (name, scale, pose), the view (camera pose and the seed of its noise);
per grasp the pose, the opening, the outcome under VGN's rule and whether the object passed the
lift check (`pack`). The TSDF
comes back from a record by `scene_tsdf` (the objects re-posed, the view re-rendered with the
same noise, open3d's integration); datamodules/grasp6d.py rebuilds them into its cache on first
use. Folders are sharded and resumable as sim/labels.py's: `shard_NNNNN.npz` (its scene records)
and `manifest.json`.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from perception.cache import atomic_path
from perception.errors import GraspkitError
from sim.config import SimConfig
from sim.worlds import world_kind

LABELS6D_VERSION = 1


@dataclass
class Labels6DConfig:
    scenes_per_shard: int = 4
    candidates: int = 48  # grasps executed per scene, each from the same settled state
    best_share: float = 0.5  # of them, the sampler's best collision-free ones; the rest uniform over all
    kinds: tuple = ("pile", "packed")  # scene types, alternating by seed
    poisson: float = 4.0  # objects per scene: Poisson(this) + 1 (VGN's) ...
    max_objects: int = 5  # ... at most this many
    views: tuple = ("side", "edge")  # the protocols' views (with their noise), drawn per scene
    points: int = 96  # surface points the sampler draws per scene
    random_azimuth: bool = True  # the side view's azimuth drawn per scene (GIGA's test view is one of them)
    # the uniform candidates moved along their approach by U(lo, hi) m (VGN draws a grasp's depth
    # along the surface normal): failures too shallow or too deep, where the sampler puts none
    depth_jitter: tuple = (0.0, 0.0)
    # antipodal: sim/antipodal.py's candidates (approach along the normal); cone: perception.grasp_candidates'
    # (approaches in a cone around it), with `near_share` of the grasps near-misses around the best ones
    sampler: str = "antipodal"
    near_share: float = 0.0  # cone sampler: share of the executed grasps that are the best ones moved a little

    @classmethod
    def from_dict(cls, d: dict | None) -> "Labels6DConfig":
        d = dict(d or {})
        unknown = sorted(set(d) - set(cls.__dataclass_fields__))
        if unknown:
            raise GraspkitError(f"unknown labels6d setting(s) {unknown} (known: {', '.join(cls.__dataclass_fields__)})")
        out = cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})
        if out.sampler not in ("antipodal", "cone"):
            raise GraspkitError(f"labels6d sampler must be antipodal or cone, not {out.sampler!r}")
        bad = sorted(set(out.kinds) - set(KINDS))
        if bad:
            raise GraspkitError(f"unknown labels6d scene kind(s) {bad} (known: {', '.join(KINDS)})")
        return out


def shard_seeds(shard: int, lc: Labels6DConfig, seed: int) -> list[int]:
    return [int(seed) * 1_000_000 + shard * lc.scenes_per_shard + k for k in range(lc.scenes_per_shard)]


def object_sets(objects: str = "vgn") -> dict:
    """The train objects of a world kind (sim/worlds.py; loaded once per process, callers only read
    them): VGN's pile and packed train sets (417 meshes), or graspkit's graspable YCB train meshes at
    true scale (`ycb`, the strict protocol's; their convex decompositions are built once into .cache/sim)."""
    return world_kind(objects).train_sets()


def _world(cfg: SimConfig):
    return world_kind(cfg).make(cfg)


def _pose_list(T: np.ndarray) -> list:
    return [[float(v) for v in row] for row in np.asarray(T, float)]


def render_view(posed: list, cfg: SimConfig, view: str, noise_seed: list[int]):
    """The scene's one view as a protocol renders it: its camera pose and depth noise drawn from `noise_seed`."""
    from sim.camera import camera_pose, render, view_noise

    rng = np.random.default_rng(noise_seed)
    T = camera_pose(cfg.camera, view, rng)
    return render(posed, cfg.camera, T, rng, table_half=0.5, noise=view_noise(cfg.camera, view))


def posed_from_record(scene: dict, sets: dict) -> list:
    """(uid, name, world vertices, triangles) of a scene record's objects (World.posed_meshes' form)."""
    assets = sets[OBJECT_SET[scene["kind"]]]
    out = []
    for k, o in enumerate(scene["objects"]):
        if o["name"] not in assets:
            raise GraspkitError(f"scene {scene['seed']}: object {o['name']!r} is not in VGN's {OBJECT_SET[scene['kind']]}/train set")
        a = assets[o["name"]]
        T = np.asarray(o["T_world_mesh"], float)
        out.append((k + 1, a.name, (a.vertices * float(o["scale"])) @ T[:3, :3].T + T[:3, 3], a.triangles))
    return out


def scene_tsdf(scene: dict, cfg: SimConfig, sets: dict, resolution: int = 40) -> np.ndarray:
    """The net's (R, R, R) grid of a scene record's view, rebuilt: the objects at their recorded
    poses, the view rendered with the recorded noise seed (perception.grasp6d.observation_grid)."""
    from perception.grasp6d import observation_grid

    obs = render_view(posed_from_record(scene, sets), cfg, scene["view"], scene["noise_seed"])
    return observation_grid(obs.depth, obs.K, obs.T_world_camera, resolution)


def label_scene(sets: dict, cfg: SimConfig, lc: Labels6DConfig, seed: int, grid_resolution: int | None = None) -> dict:
    """One scene record (module docstring): generate, render, sample, execute every candidate.
    With `grid_resolution`, the record also holds (under `_grid`) the net's grid of the view seen
    here, which `scene_tsdf` must give back from the record alone."""
    from perception.grasp6d import observation_grid
    from sim.antipodal import AntipodalConfig, AntipodalPlanner, Observation3D
    from sim.gripper import APPROACH_COLLISION, PREGRASP_COLLISION
    from sim.protocol import SensorInput

    rng = np.random.default_rng([seed, 21])
    kind = lc.kinds[seed % len(lc.kinds)]
    n = int(min(rng.poisson(lc.poisson) + 1, lc.max_objects))
    view = str(lc.views[int(rng.integers(len(lc.views)))])
    noise_seed = [int(seed), 23]
    if kind in SINGLE:  # one object: VGN's placed as packed scenes place theirs (upright), a YCB mesh dropped
        n = 1
        if kind == "single_true":  # at the mesh's own size
            from dataclasses import replace

            cfg = replace(cfg, protocol=replace(cfg.protocol, packed_scale=(1.0, 1.0)))
    world, hand = _world(cfg)
    timings = {}
    try:
        t0 = time.perf_counter()
        placed = {"pile": "pile", "ycb_single": "single"}.get(kind, "packed")
        info = world.generate(placed, sets[OBJECT_SET[kind]], n, seed)
        objects = [{"name": b.name, "scale": float(b.scale), "T_world_mesh": _pose_list(world.pose(uid))}
                   for uid, b in world.bodies.items()]
        t1 = time.perf_counter()
        obs = render_view(world.posed_meshes(), cfg, view, noise_seed)
        grid = None if grid_resolution is None else observation_grid(obs.depth, obs.K, obs.T_world_camera, grid_resolution)
        if lc.sampler == "cone":
            chosen = pick_cone(obs, lc, rng)
        else:
            sampler = AntipodalPlanner(AntipodalConfig(points=lc.points, checked=10 ** 9, keep=10 ** 9))
            o3d_obs = Observation3D(SensorInput(obs.rgb, obs.depth, obs.K, obs.T_world_camera), sampler.cfg)
            cands = sampler.candidates(o3d_obs, rng)
            chosen = pick_candidates(cands, o3d_obs, sampler, lc, rng)
        t2 = time.perf_counter()
        state = world.save_state()
        grasps = []
        for source, (score, T, width) in chosen:
            out = hand.execute(T, width, remove=False)
            contact = out.contact_on_approach
            if contact is None and out.cause == APPROACH_COLLISION:  # the strict protocol stops at a contact
                contact = True
            elif contact is None and out.cause != PREGRASP_COLLISION:  # the approach was completed without one
                contact = False
            grasps.append({"T_world_grasp": _pose_list(T), "width": round(float(width), 5), "score": round(float(score), 4),
                           "source": source, "success": bool(out.success), "cause": out.cause,
                           "lifted": bool(out.lift_check) if out.lift_check is not None else False,
                           "contact": None if contact is None else bool(contact),
                           "object": out.object})
            world.restore_state(state)
        t3 = time.perf_counter()
        timings = {"scene_s": round(t1 - t0, 3), "sample_s": round(t2 - t1, 3), "execute_s": round(t3 - t2, 3)}
        record = {"seed": int(seed), "kind": kind, "objects": objects, "placed": n, "left_out": info.removed,
                  "view": view, "noise_seed": noise_seed, "T_world_camera": _pose_list(obs.T_world_camera),
                  "grasps": grasps, "timings": timings}
        if grid is not None:
            record["_grid"] = grid
        return record
    finally:
        world.close()


def pick_candidates(cands: list, obs, sampler, lc: Labels6DConfig, rng) -> list:
    """`best_share` of `candidates` from the best collision-free candidates, the rest uniform over all."""
    if not cands:
        return []
    n_best = int(round(lc.best_share * lc.candidates))
    best, taken = [], set()
    for i, (score, T, width) in enumerate(cands):
        if len(best) >= n_best:
            break
        if not obs.collides(T, sampler._hand):
            best.append(("best", cands[i]))
            taken.add(i)
    rest = [i for i in range(len(cands)) if i not in taken]
    k = min(lc.candidates - len(best), len(rest))
    uniform = [("uniform", cands[int(i)]) for i in rng.choice(rest, size=k, replace=False)] if k > 0 else []
    lo, hi = (float(v) for v in lc.depth_jitter)
    if hi > lo:
        uniform = [(src, (score, _along_approach(T, rng.uniform(lo, hi)), width)) for src, (score, T, width) in uniform]
    return best + uniform


def pick_cone(obs, lc: Labels6DConfig, rng) -> list:
    """The cone sampler's grasps to execute: `best_share` the best collision-free candidates by
    the geometric score, `near_share` near-misses (a best one moved by up to 1 cm and turned by up
    to 15 degrees), the rest uniform over every candidate, collisions included (hard negatives),
    moved along their approach by `depth_jitter`."""
    from scipy.spatial.transform import Rotation

    from perception.grasp_candidates import CandidateConfig, ViewVolume, sample, sweep_states

    vol = ViewVolume([(obs.depth, obs.K, obs.T_world_camera)], CandidateConfig(candidates=lc.points * 8))
    cand = sample(vol, rng)
    if not len(cand):
        return []
    free = np.flatnonzero(~sweep_states(vol, cand.T).collides)
    best = free[np.argsort(-cand.score[free], kind="stable")][: int(round(lc.best_share * lc.candidates))]
    out = [("best", (float(cand.score[i]), cand.T[i], float(cand.width[i]))) for i in best]
    n_near = int(round(lc.near_share * lc.candidates)) if len(best) else 0
    for i in rng.choice(best, size=n_near) if n_near else []:
        T = np.array(cand.T[i])
        T[:3, :3] = Rotation.from_rotvec(rng.normal(0.0, 1.0, 3) * np.radians(15) / 1.7).as_matrix() @ T[:3, :3]
        T[:3, 3] += rng.uniform(-0.01, 0.01, 3)
        out.append(("near", (float(cand.score[i]), T, float(cand.width[i]))))
    rest = np.setdiff1d(np.arange(len(cand)), best)
    k = min(lc.candidates - len(out), len(rest))
    lo, hi = (float(v) for v in lc.depth_jitter)
    for i in rng.choice(rest, size=k, replace=False) if k > 0 else []:
        T = cand.T[i] if hi <= lo else _along_approach(cand.T[i], rng.uniform(lo, hi))
        out.append(("uniform", (float(cand.score[i]), T, float(cand.width[i]))))
    return out


def _along_approach(T: np.ndarray, d: float) -> np.ndarray:
    out = np.array(T, float)
    out[:3, 3] += d * out[:3, 2]
    return out


# scene kinds: VGN's pile and packed; one object of the packed train set at VGN's packed scale, or
# one of the pile train set at its mesh's own size (true scale)
# ycb_single: one of graspkit's YCB train meshes at true scale dropped at a random pose (the strict world's)
KINDS = ("pile", "packed", "single", "single_true", "ycb_single")
SINGLE = ("single", "single_true", "ycb_single")
OBJECT_SET = {"pile": "pile", "packed": "packed", "single": "packed", "single_true": "pile", "ycb_single": "ycb"}
SOURCES = ("best", "uniform", "near")


def pack(scenes: list[dict], names: list[str]) -> dict:
    """Scene records as arrays (a shard file): per scene its seed, kind, view, noise seed, camera;
    per object its scene, name (an index into `names`), scale and pose (float64: the TSDF is rebuilt
    from them bit for bit); per grasp its scene, position and xyzw quaternion (float32), opening,
    score, source, VGN's outcome and cause, and the lift check."""
    from scipy.spatial.transform import Rotation

    from sim.camera import VIEWS
    from sim.gripper import CAUSES

    objs = [(k, o) for k, sc in enumerate(scenes) for o in sc["objects"]]
    grasps = [(k, g) for k, sc in enumerate(scenes) for g in sc["grasps"]]
    T = np.array([g["T_world_grasp"] for _, g in grasps], float).reshape(-1, 4, 4)
    return {
        "seed": np.array([sc["seed"] for sc in scenes], np.int64),
        "kind": np.array([KINDS.index(sc["kind"]) for sc in scenes], np.int8),
        "view": np.array([VIEWS.index(sc["view"]) for sc in scenes], np.int8),
        "noise_seed": np.array([sc["noise_seed"] for sc in scenes], np.int64).reshape(-1, 2),
        "placed": np.array([sc["placed"] for sc in scenes], np.int8),
        "T_world_camera": np.array([sc["T_world_camera"] for sc in scenes], float).reshape(-1, 4, 4),
        "object_scene": np.array([k for k, _ in objs], np.int32),
        "object_name": np.array([names.index(o["name"]) for _, o in objs], np.int16),
        "object_scale": np.array([o["scale"] for _, o in objs], float),
        "object_T": np.array([o["T_world_mesh"] for _, o in objs], float).reshape(-1, 4, 4),
        "grasp_scene": np.array([k for k, _ in grasps], np.int32),
        "grasp_position": T[:, :3, 3].astype(np.float32),
        "grasp_quaternion": (Rotation.from_matrix(T[:, :3, :3]).as_quat() if len(T) else np.zeros((0, 4))).astype(np.float32),
        "grasp_width": np.array([g["width"] for _, g in grasps], np.float32),
        "grasp_score": np.array([g["score"] for _, g in grasps], np.float32),
        "grasp_source": np.array([SOURCES.index(g["source"]) for _, g in grasps], np.int8),
        "grasp_success": np.array([g["success"] for _, g in grasps], bool),
        "grasp_lifted": np.array([g["lifted"] for _, g in grasps], bool),
        "grasp_cause": np.array([CAUSES.index(g["cause"]) for _, g in grasps], np.int8),
        # the hand stopped at a contact on its approach: 1, 0, or -1 where the record does not say
        "grasp_contact": np.array([-1 if g.get("contact") is None else int(g["contact"]) for _, g in grasps], np.int8),
    }


def unpack(arrays: dict, names: list[str]) -> list[dict]:
    """The scene records of a shard's arrays (pack's inverse; grasp poses at float32)."""
    from scipy.spatial.transform import Rotation

    from sim.camera import VIEWS
    from sim.gripper import CAUSES

    n = len(arrays["seed"])
    scenes = [{"seed": int(arrays["seed"][k]), "kind": KINDS[arrays["kind"][k]], "view": VIEWS[arrays["view"][k]],
               "noise_seed": [int(v) for v in arrays["noise_seed"][k]], "placed": int(arrays["placed"][k]),
               "T_world_camera": arrays["T_world_camera"][k].tolist(), "objects": [], "grasps": []} for k in range(n)]
    for k, i, sc, T in zip(arrays["object_scene"], arrays["object_name"], arrays["object_scale"], arrays["object_T"]):
        scenes[k]["objects"].append({"name": names[i], "scale": float(sc), "T_world_mesh": T.tolist()})
    q = arrays["grasp_quaternion"]
    contact = arrays.get("grasp_contact")  # older shards do not record it
    R = Rotation.from_quat(q.astype(float)).as_matrix() if len(q) else np.zeros((0, 3, 3))
    for j, k in enumerate(arrays["grasp_scene"]):
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R[j], arrays["grasp_position"][j]
        scenes[k]["grasps"].append({"T_world_grasp": T.tolist(), "width": float(arrays["grasp_width"][j]),
                                    "score": float(arrays["grasp_score"][j]), "source": SOURCES[arrays["grasp_source"][j]],
                                    "success": bool(arrays["grasp_success"][j]), "lifted": bool(arrays["grasp_lifted"][j]),
                                    "cause": CAUSES[arrays["grasp_cause"][j]],
                                    "contact": None if contact is None or contact[j] < 0 else bool(contact[j])})
    return scenes


def object_names(objects: str = "vgn") -> list[str]:
    """Every train object's name, sorted (a shard stores objects as indices into it)."""
    return sorted({n for s in object_sets(objects).values() for n in s})


def _one_shard(folder: str, shard: int, cfg_dict: dict, lc_dict: dict, seed: int, header: dict) -> dict:
    from perception.native import quiet_c_output
    from sim.labels import record_shard

    cfg, lc = SimConfig.from_dict(cfg_dict), Labels6DConfig.from_dict(lc_dict)
    sets = object_sets(cfg.protocol.objects)
    started = time.perf_counter()
    with quiet_c_output():
        scenes = [label_scene(sets, cfg, lc, s) for s in shard_seeds(shard, lc, seed)]
    seconds = time.perf_counter() - started
    name = f"shard_{shard:05d}.npz"
    with atomic_path(Path(folder) / name) as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, **pack(scenes, header["object_names"]))
    grasps = [g for s in scenes for g in s["grasps"]]
    causes = {}
    for g in grasps:
        causes[g["cause"]] = causes.get(g["cause"], 0) + 1
    entry = {"seeds": shard_seeds(shard, lc, seed), "scenes": len(scenes), "grasps": len(grasps),
             "successes": int(sum(g["success"] for g in grasps)), "lifted": int(sum(g["success"] and g["lifted"] for g in grasps)),
             "causes": causes, "seconds": round(seconds, 1)}
    record_shard(Path(folder), header, name, entry, [], lines_file=None)
    return entry


def generate(folder: Path, shards: range, cfg: SimConfig, lc: Labels6DConfig, seed: int = 0, n_jobs: int = 2,
             progress: bool = True) -> dict:
    """Write the shards of `shards` missing from `folder` (joblib over `n_jobs` processes); returns
    the manifest. A folder made with other settings is refused."""
    from joblib import Parallel, delayed
    from tqdm.auto import tqdm

    from sim.labels import check_folder

    from dataclasses import replace

    have = set(object_sets(cfg.protocol.objects))
    missing = sorted({k for k in lc.kinds if OBJECT_SET[k] not in have})
    if missing:
        raise GraspkitError(f"scene kind(s) {', '.join(missing)} need other objects than protocol={cfg.protocol.name}'s "
                            f"world ({', '.join(sorted(have))}): VGN's sets run under protocol=vgn_checked or vgn, "
                            "ycb_single under protocol=strict")
    folder = Path(folder)
    if lc.random_azimuth:
        cfg = replace(cfg, camera=replace(cfg.camera, side_azimuth_deg=None))
    folder.mkdir(parents=True, exist_ok=True)
    header = {"version": LABELS6D_VERSION, "kind": "labels6d", "seed": int(seed), "labels": asdict(lc), "sim": asdict(cfg),
              "object_sets": {k: sorted(v) for k, v in object_sets(cfg.protocol.objects).items()},
              "object_names": object_names(cfg.protocol.objects)}
    done = check_folder(folder, header, asdict(Labels6DConfig()))
    todo = [s for s in shards if f"shard_{s:05d}.npz" not in done or not (folder / f"shard_{s:05d}.npz").is_file()]
    jobs = (delayed(_one_shard)(str(folder), s, asdict(cfg), asdict(lc), seed, header) for s in todo)
    for _ in tqdm(Parallel(n_jobs=n_jobs, return_as="generator_unordered")(jobs), total=len(todo), unit="shard",
                  desc="labelling 6-DoF grasps", disable=None if progress else True):
        pass
    from sim.labels import read_manifest

    return read_manifest(folder) or {**header, "shards": {}}


def read_scenes(folder: Path) -> list[dict]:
    """Every scene record of a label folder, in shard order (the manifest's shards only)."""
    from sim.labels import read_manifest

    folder = Path(folder)
    manifest = read_manifest(folder)
    if manifest is None:
        raise GraspkitError(f"{folder} holds no 6-DoF grasp labels (no manifest.json); make them with "
                            "graspkit sim experiment=labels6d labels6d.folder=...")
    if manifest.get("kind") != "labels6d":
        raise GraspkitError(f"{folder} holds planar grasp labels (sim/labels.py), not 6-DoF ones")
    return [s for name in sorted(manifest["shards"]) for s in read_shard(folder / name, manifest["object_names"])]


def read_shard(path: Path, names: list[str]) -> list[dict]:
    from perception.image_io import read_npz

    return unpack(read_npz(path, "label shard (in the manifest)"), names)


def summary(manifest: dict) -> dict:
    shards = manifest.get("shards", {}).values()
    grasps = sum(s["grasps"] for s in shards)
    seconds = sum(s["seconds"] for s in shards)
    ok = sum(s["successes"] for s in shards)
    return {"shards": len(manifest.get("shards", {})), "scenes": sum(s["scenes"] for s in shards), "grasps": grasps,
            "positive_share": round(ok / grasps, 4) if grasps else None,
            "grasps_per_core_second": round(grasps / seconds, 2) if seconds else None}


# the scorer's failure-cause classes (models/grasp_scorer.py's auxiliary head)
SCORER_CAUSES = ("success", "contact on the approach", "pre-grasp collision", "nothing between the fingers",
                 "slipped during the lift", "not lifted 2 cm")


def scorer_labels(grasps: list[dict], vgn_rule: bool = True) -> np.ndarray:
    """(n, 3) int8 per executed grasp: success under VGN's rule; under the strict rule (a success
    that passed the lift check with no contact on the approach); the failure cause (SCORER_CAUSES).
    -1 where the record does not say: the strict rule in records made before the contact on the
    approach was kept; VGN's rule in the strict world's records (`vgn_rule` false: the hand stops
    at a contact there, so VGN's outcome was never seen)."""
    from sim.gripper import EMPTY, NOT_LIFTED, PREGRASP_COLLISION, SLIPPED, SUCCESS

    out = np.full((len(grasps), 3), -1, np.int8)
    for k, g in enumerate(grasps):
        if vgn_rule:
            out[k, 0] = int(bool(g["success"]))
        contact, pre = g.get("contact"), g["cause"] == PREGRASP_COLLISION
        if pre:
            out[k, 1], out[k, 2] = 0, 2
        elif contact is not None:
            out[k, 1] = int(bool(g["success"]) and bool(g["lifted"]) and not contact)
            if contact:
                out[k, 2] = 1
            elif g["cause"] == SUCCESS:
                out[k, 2] = 0 if g["lifted"] else 5
            else:
                out[k, 2] = {EMPTY: 3, SLIPPED: 4, NOT_LIFTED: 5}.get(g["cause"], -1)
    return out


def scene_candidates(scene: dict, cfg: SimConfig, sets: dict, ccfg=None) -> tuple[np.ndarray, np.ndarray]:
    """A scene record's executed grasps as the scorer's inputs and targets, rebuilt: the view
    re-rendered from the record (as `scene_tsdf`), its view volume, each grasp's crop seeded by
    [scene seed, grasp index] (perception.grasp_candidates). Returns (n, input_size) float32, (n, 3) int8."""
    from perception.grasp_candidates import CandidateConfig, ViewVolume, candidates_from_poses, crops, encode

    ccfg = ccfg or CandidateConfig()
    grasps = scene["grasps"]
    if not grasps:
        from perception.grasp_candidates import input_size

        return np.zeros((0, input_size(ccfg)), np.float32), np.zeros((0, 3), np.int8)
    obs = render_view(posed_from_record(scene, sets), cfg, scene["view"], scene["noise_seed"])
    vol = ViewVolume([(obs.depth, obs.K, obs.T_world_camera)], ccfg)
    cand = candidates_from_poses(vol, np.array([g["T_world_grasp"] for g in grasps], float),
                                 np.array([g["width"] for g in grasps], float))
    x = encode(crops(vol, cand, [[int(scene["seed"]), k] for k in range(len(grasps))]))
    return x, scorer_labels(grasps, vgn_rule=cfg.protocol.success == "vgn")
