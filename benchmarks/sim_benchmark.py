"""The physics benchmark's speed (sim/): ms per stage of an attempt and per round of clutter
removal, with the trivial `highest` planner on the test meshes (2 threads; printed, never
asserted). Scene generation, rendering, one grasp execution (with the settle after it) and a
whole round of 5 objects; and the grasp-label generator (sim/labels.py) on train-mesh scenes:
executed and labelled grasps per second in one process (`graspkit sim mode=labels labels.jobs=N` runs N).

    python benchmarks/sim_benchmark.py [--rounds 5] [--scene pile]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from common import ROOT, report

os.environ.setdefault("OMP_NUM_THREADS", "2")

import numpy as np  # noqa: E402


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--scene", default="pile", choices=("pile", "packed"))
    args = p.parse_args()
    from graspkit.tasks.sim.object_sets import mesh_set
    from graspkit.tasks.sim.settings import read_sim_config
    from graspkit.tasks.sim.planners import TrivialPlanner
    from sim.camera import camera_pose, render
    from sim.gripper import Gripper
    from sim.protocol import Recorder, round_seed, run_round
    from sim.world import World

    cfg = read_sim_config()
    started = time.perf_counter()
    assets, _ = mesh_set(cfg, ROOT / "data" / "ycb_meshes", "test")
    load_s = time.perf_counter() - started
    gen, ren, exe = [], [], []
    planner = TrivialPlanner("highest")
    for r in range(args.rounds):
        world = World(cfg)
        gripper = Gripper(world)
        t = time.perf_counter()
        world.generate(args.scene, assets, 5, round_seed(99, r))
        gen.append(time.perf_counter() - t)
        rng = np.random.default_rng(r)
        t = time.perf_counter()
        obs = render(world.posed_meshes(), cfg.camera, camera_pose(cfg.camera, "overhead"), rng)
        ren.append(time.perf_counter() - t)
        from sim.protocol import SensorInput

        grasps = planner.plan(SensorInput(obs.rgb, obs.depth, obs.K, obs.T_world_camera), rng)
        if grasps:
            t = time.perf_counter()
            gripper.execute(grasps[0].T_world_grasp)
            world.settle()
            exe.append(time.perf_counter() - t)
        world.close()
    rounds, attempts = [], 0
    for r in range(args.rounds):
        rec = Recorder(None)
        t = time.perf_counter()
        run_round(assets, planner, cfg, args.scene, round_seed(98, r), 5, rec)
        rounds.append(time.perf_counter() - t)
        attempts += sum(1 for row in rec.rows if row.get("executed"))
    from sim.labels import LabelConfig, label_scene

    train, _ = mesh_set(cfg, ROOT / "data" / "ycb_meshes", "train")
    t, labelled = time.perf_counter(), []
    for r in range(max(1, args.rounds // 2)):
        labelled += label_scene(train, cfg, LabelConfig(candidates=16), 77 + r).grasps
    label_s = time.perf_counter() - t
    ms = lambda xs: f"{1000 * statistics.median(xs):.0f} ms (median of {len(xs)})"  # noqa: E731
    report(f"physics benchmark, {args.scene} scenes of 5 test meshes", [
        ("load the test meshes (decompositions cached)", f"{load_s:.1f} s"),
        (f"generate a {args.scene} scene (drop and settle)", ms(gen)),
        ("render one 640x480 RGB-D view", ms(ren)),
        ("execute one grasp, then settle", ms(exe) if exe else "no grasp proposed"),
        ("one round (highest point planner)", f"{ms(rounds)}, {attempts / len(rounds):.1f} attempts a round"),
        ("grasp labels (generate, render, 16 candidates executed from one state)",
         f"{len(labelled) / label_s:.2f} grasps/s in one process, {100 * np.mean([g['success'] for g in labelled]):.0f} % "
         f"successful ({len(labelled)} grasps)"),
    ])


if __name__ == "__main__":
    main()
