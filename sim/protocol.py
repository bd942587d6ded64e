"""The clutter-removal protocol of VGN (Breyer et al., CoRL 2020) and GIGA (Jiang et al., RSS
2021), and single-object trials, for any planner behind `Planner`.

A round: a scene of `n_objects` objects (pile or packed), then repeatedly: observe (one RGB-D
view), plan, execute the best grasp (the best one the arm can reach, with a reach filter), let
the scene settle and drop what left the workspace. A round ends at an empty workspace, when
the planner proposes nothing, after `max_failures` failures in a row, or after `max_attempts`.

GSR = successful grasps / executed grasps; DR = objects removed by grasps / objects placed.
Both are computed over a seed's rounds; tables give mean +- std over seeds. Every attempt is a
JSON line (`Recorder`), with the cause of each failure.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Callable

import numpy as np

from sim.camera import Observation, camera_pose, render
from sim.config import SimConfig
from sim.gripper import NO_GRASP, UNREACHABLE
from sim.objects import MeshAsset
from sim.types import Grasp, Planner, SensorInput, valid_points  # noqa: F401  (the benchmark's types, sim/types.py)
from sim.worlds import in_view as _in_view
from sim.worlds import world_kind


class Recorder:
    """One JSON line per attempt in `path` (appended, flushed per line), and with `pictures`
    a JPEG of each observation with the chosen grasp."""

    def __init__(self, path: Path | None, pictures: Path | None = None):
        self.path = None if path is None else Path(path)
        self.pictures = None if pictures is None else Path(pictures)
        self.rows: list[dict] = []
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        if self.pictures is not None:
            self.pictures.mkdir(parents=True, exist_ok=True)

    def add(self, row: dict, obs: Observation | None = None, grasp: Grasp | None = None) -> None:
        if self.pictures is not None and obs is not None:
            planner = "".join(c if c.isalnum() else "_" for c in row["planner"]).strip("_")
            name = f"{planner}_{row['scene']}_{row['round_seed']}_{row.get('view_index', row['attempt']):02d}.jpg"
            draw_attempt(obs, grasp, row["outcome"], self.pictures / name)
            row["picture"] = name
        self.rows.append(row)
        if self.path is not None:
            with open(self.path, "a") as fh:
                fh.write(json.dumps(row, sort_keys=True) + "\n")


def project(T_world_camera: np.ndarray, K: np.ndarray, p_world) -> np.ndarray:
    T = np.linalg.inv(T_world_camera)
    p = T[:3, :3] @ np.asarray(p_world, float) + T[:3, 3]
    uv = K @ p
    return uv[:2] / uv[2]


def draw_attempt(obs: Observation, grasp: Grasp | None, outcome: str, path: Path, scale: float = 0.5) -> Path:
    """The observation's RGB with the grasp's jaws (green: lifted, red: failed) and the outcome."""
    import cv2

    img = cv2.cvtColor(obs.rgb, cv2.COLOR_RGB2BGR)
    colour = (60, 200, 60) if outcome == "success" else (40, 40, 220)
    if grasp is not None:
        T = np.asarray(grasp.T_world_grasp)
        c, x = T[:3, 3], T[:3, 0]
        y = T[:3, 1]
        half = max(grasp.width, 0.02) / 2
        for side in (-1, 1):
            a = project(obs.T_world_camera, obs.K, c + side * half * x - 0.01 * y)
            b = project(obs.T_world_camera, obs.K, c + side * half * x + 0.01 * y)
            cv2.line(img, tuple(np.round(a).astype(int)), tuple(np.round(b).astype(int)), colour, 3)
        a = project(obs.T_world_camera, obs.K, c - half * x)
        b = project(obs.T_world_camera, obs.K, c + half * x)
        cv2.line(img, tuple(np.round(a).astype(int)), tuple(np.round(b).astype(int)), colour, 1)
    img = cv2.resize(img, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    cv2.putText(img, outcome, (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, colour, 1, cv2.LINE_AA)
    cv2.imwrite(str(path), img, [cv2.IMWRITE_JPEG_QUALITY, 85])
    return path


def round_seed(seed: int, r: int) -> int:
    """The scene seed of round r of a job seeded `seed` (seeds never share a scene)."""
    return int(seed) * 100_000 + int(r)


def make_world(cfg: SimConfig):
    """The protocol's world and hand, from its world kind (sim/worlds.py)."""
    return world_kind(cfg).make(cfg)


def in_view(sensor: SensorInput, cfg: SimConfig) -> bool:
    """VGN's and Edge's crop of the view is not empty (sim.worlds.in_view)."""
    return _in_view(valid_points(sensor), cfg.world.workspace)


def task_arguments(planner, kind, world, task: str | None) -> dict:
    """The keyword arguments of a task-aware planner's `plan`: `task` where it takes one, `truth`
    (the world kind's ground truth: the oracle's) where it takes that, and `tool` (the round's tool
    name: a learned planner picks the fold net that never saw it) where it takes that."""
    if task is None:
        return {}
    import inspect

    try:
        params = inspect.signature(planner.plan).parameters
    except (TypeError, ValueError):
        return {}
    out = {"task": task} if "task" in params else {}
    if "truth" in params and hasattr(kind, "truth"):
        out["truth"] = kind.truth(world)
    if "tool" in params and world.bodies:
        out["tool"] = next(iter(world.bodies.values())).name
    return out


def run_round(assets: dict[str, MeshAsset], planner: Planner, cfg: SimConfig, kind: str, seed: int,
              n_objects: int, recorder: Recorder, reach: Callable[[np.ndarray], bool] | None = None,
              on_attempt: Callable[[Observation, Grasp | None, dict], None] | None = None,
              on_phase: Callable | None = None, max_attempts: int | None = None, task: str | None = None) -> dict:
    """One round of clutter removal (pile or packed) or one single-object trial (kind single:
    one attempt), under cfg.protocol. Returns the round's summary; every attempt goes to `recorder`.

    `on_attempt(obs, grasp, row)` after each executed grasp; `on_phase(world, hand, phase)` at each
    phase of an execution (the film); `max_attempts` caps the round below the protocol's cap. With
    `task` (the tool protocol: use or handover) the planner gets the task's name, and the oracle the
    world kind's ground truth, where its `plan` takes them; the world kind judges the attempt."""
    from sim.camera import view_noise
    from sim.gripper import EMPTY_VIEW

    world_kind_ = world_kind(cfg)
    world, gripper = world_kind_.make(cfg)
    try:
        info = world.generate(kind, assets, n_objects, seed)
        rng = np.random.default_rng([seed, 7])
        ex, pr = cfg.execution, cfg.protocol
        successes = failures = attempts = skipped = 0
        end = "cleared"
        cap = 1 if kind in ("single", "tool") else (pr.max_attempts or np.inf)
        cap = min(cap, max_attempts) if max_attempts is not None else cap
        noise = view_noise(cfg.camera, planner.view)
        views = 0
        while True:
            if not world.bodies:
                end = "cleared"
                break
            if attempts >= cap:
                end = "attempts"
                break
            obs = render(world.posed_meshes(), cfg.camera, camera_pose(cfg.camera, planner.view, rng), rng,
                         table_half=0.5, noise=noise)
            sensor = SensorInput(obs.rgb, obs.depth, obs.K, obs.T_world_camera)
            row = {"planner": planner.name, "scene": kind, "protocol": pr.name, "view": planner.view,
                   "round_seed": int(seed), "attempt": attempts, "view_index": views,
                   "objects_placed": info.objects,
                   "objects_left": sorted(b.name for b in world.bodies.values()), "placement_tries": info.tries}
            if task is not None:
                row["task"] = task
            views += 1
            if world_kind_.ends_on_empty_view and not in_view(sensor, cfg):
                row.update(outcome=EMPTY_VIEW, success=False, executed=False)
                recorder.add(row, obs, None)
                end = "empty view"
                break
            started = time.perf_counter()
            grasps = list(planner.plan(sensor, rng, **task_arguments(planner, world_kind_, world, task)))
            row["plan_ms"] = round(1000 * (time.perf_counter() - started), 1)
            if getattr(planner, "last_model", None):  # a learned labeller's net (a fold's: the tool never in its training)
                row["labeller_model"] = planner.last_model
            if reach is not None and grasps:
                reachable = [g for g in grasps if reach(g.T_world_grasp)]
                row["unreachable_grasps"] = len(grasps) - len(reachable)
                if not reachable:
                    row.update(outcome=UNREACHABLE, success=False, executed=False)
                    recorder.add(row, obs, grasps[0])
                    end = "unreachable"
                    break
                grasps = reachable
            if not grasps:
                row.update(outcome=NO_GRASP, success=False, executed=False)
                recorder.add(row, obs, None)
                skipped += 1
                if skipped < pr.no_grasp_views:  # Edge's skip_time: a new random view, the round ends at the 3rd
                    continue
                end = "no grasp"
                break
            grasp = grasps[0]
            started = time.perf_counter()
            phase = None if on_phase is None else (lambda name: on_phase(world, gripper, name))
            outcome = gripper.execute(grasp.T_world_grasp, grasp.width, on_phase=phase)
            world.settle()
            fell = world.remove_outside()
            exec_ms = 1000 * (time.perf_counter() - started)
            attempts += 1
            row.update(grasp=grasp.as_dict(), outcome=outcome.cause, success=outcome.success, executed=True,
                       object=outcome.object, opening_m=None if outcome.opening is None else round(outcome.opening, 5),
                       lift_check=outcome.lift_check,
                       lowest_m=None if outcome.lowest_m is None else round(outcome.lowest_m, 4),
                       contact_on_approach=outcome.contact_on_approach,
                       sim_steps=outcome.steps, exec_ms=round(exec_ms, 1), fell_out=fell)
            if task is not None:
                row.update(world_kind_.judge(world, outcome, task))
                if recorder.pictures is not None and hasattr(world_kind_, "picture"):
                    row["contacts_picture"] = world_kind_.picture(world, row, outcome, recorder.pictures)
            recorder.add(row, obs, grasp)
            if on_attempt is not None:
                on_attempt(obs, grasp, row)
            if row["success"]:
                successes += 1
                failures = 0
            else:
                failures += 1
                if failures >= ex.max_failures:
                    end = "failures"
                    break
        return {"planner": planner.name, "scene": kind, "round_seed": int(seed), "objects": len(info.objects),
                "attempts": attempts, "successes": successes, "end": end, "left_out_of_workspace": info.removed,
                "views_without_grasp": skipped}
    finally:
        world.close()


def summarize(rows: list[dict]) -> dict:
    """GSR and DR of a set of attempt records (one seed's rounds): executed grasps only count
    as attempts; objects placed are counted once per round."""
    rounds = {}
    for r in rows:
        rounds.setdefault((r["scene"], r["round_seed"]), len(r["objects_placed"]))
    executed = [r for r in rows if r.get("executed")]
    successes = sum(bool(r["success"]) for r in executed)
    placed = sum(rounds.values())
    causes = {}
    for r in rows:
        if not r["success"]:
            causes[r["outcome"]] = causes.get(r["outcome"], 0) + 1
    # the lift check on the counted successes (under VGN's rule a success need not pass it)
    won = [r for r in executed if r["success"]]
    lifted = sum(r.get("lift_check") is True for r in won)
    return {"rounds": len(rounds), "attempts": len(executed), "successes": successes, "objects": placed,
            # no executed grasp: GSR is undefined (None), DR is 0
            "gsr": successes / len(executed) if executed else None, "dr": successes / placed if placed else 0.0,
            "lifted_share": lifted / len(won) if won else None, "successes_failing_lift_check": len(won) - lifted,
            "contact_on_approach": sum(bool(r.get("contact_on_approach")) for r in executed),
            "causes": dict(sorted(causes.items()))}


def read_records(path: Path) -> list[dict]:
    from perception.errors import GraspkitError

    rows = []
    path = Path(path)
    if not path.is_file():
        raise GraspkitError(f"attempt records not found: {path}")
    for k, line in enumerate(path.read_text().splitlines(), 1):
        if not line.strip():
            continue
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            raise GraspkitError(f"{path}:{k} is not a JSON line") from None
    return rows
