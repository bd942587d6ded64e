"""The physics benchmark (sim/, graspkit/tasks/sim/): real PyBullet worlds with tiny scenes."""

import json

import numpy as np
import pytest

from graspkit.errors import GraspkitError
from sim.config import SimConfig
from sim.gripper import APPROACH_COLLISION, EMPTY, PREGRASP_COLLISION, SUCCESS, Gripper
from sim.protocol import Grasp, Recorder, read_records, run_round, summarize
from sim.world import World
from tests.helpers import ROOT, one_line_error_in_process, run_cli, top_down_grasp


def _world_with(assets, *placed):
    world = World(SimConfig())
    gripper = Gripper(world)
    bodies = [world.add_object(assets[name], np.eye(3), [x, y, 0.001]) for name, x, y in placed]
    world.settle()
    return world, gripper, bodies


def test_a_box_lifts_and_leaves_the_scene(sim_boxes):
    _, assets = sim_boxes
    world, gripper, _ = _world_with(assets, ("001_tall_box", 0.0, 0.0))
    outcome = gripper.execute(top_down_grasp(0, 0, 0.08))
    assert outcome.cause == SUCCESS and outcome.object == "001_tall_box"
    assert 0.045 < outcome.opening < 0.06  # the fingers rest on the 5 cm box
    assert not world.bodies  # the lifted object is removed
    world.close()


def test_a_grasp_in_empty_air_closes_on_nothing(sim_boxes):
    _, assets = sim_boxes
    world, gripper, _ = _world_with(assets, ("001_tall_box", 0.0, 0.0))
    outcome = gripper.execute(top_down_grasp(0.15, 0.0, 0.05))  # the 20 cm palm clears the box
    assert outcome.cause == EMPTY and outcome.opening < 0.008
    assert len(world.bodies) == 1
    world.close()


def test_contact_at_the_pregrasp_or_on_the_approach_fails(sim_boxes):
    _, assets = sim_boxes
    world, gripper, _ = _world_with(assets, ("001_tall_box", 0.0, 0.0), ("002_flat_box", -0.1, 0.0))
    # approach along +x at 2 cm height: the pre-grasp pose, 5 cm back, lies inside the flat box
    T = np.eye(4)
    T[:3, 2], T[:3, 0] = [1, 0, 0], [0, 1, 0]
    T[:3, 1] = np.cross(T[:3, 2], T[:3, 0])
    T[:3, 3] = [-0.05, 0.0, 0.02]
    assert gripper.execute(T).cause == PREGRASP_COLLISION
    # straight down onto the tall box's top: the fingers land on it
    assert gripper.execute(top_down_grasp(0.0, 0.0, 0.03, yaw=0.7)).cause == APPROACH_COLLISION
    assert len(world.bodies) == 2
    world.close()


class _AirPlanner:
    """Proposes a grasp in empty air, always (a planner that never lifts anything)."""

    name, view = "air", "overhead"

    def plan(self, sensor, rng):
        assert sensor.rgb.shape == (480, 640, 3) and sensor.depth.shape == (480, 640)
        return [Grasp(top_down_grasp(0.14, 0.14, 0.05), 0.08, 1.0)]


def test_a_round_stops_after_two_failures_in_a_row(sim_boxes, tmp_path):
    _, assets = sim_boxes
    rec = Recorder(tmp_path / "attempts.jsonl", tmp_path / "pictures")
    summary = run_round(assets, _AirPlanner(), SimConfig(), "packed", seed=3, n_objects=2, recorder=rec)
    assert summary["attempts"] == 2 and summary["end"] == "failures" and summary["successes"] == 0
    rows = read_records(tmp_path / "attempts.jsonl")
    assert [r["outcome"] for r in rows] == [EMPTY, EMPTY]
    assert all(r["objects_placed"] == rows[0]["objects_placed"] and r["placement_tries"] >= 2 for r in rows)
    assert sorted(p.name for p in (tmp_path / "pictures").iterdir()) == [r["picture"] for r in rows]


def test_gsr_and_dr_by_hand():
    rows = [  # round 1: 3 objects, success, success, fail, fail; round 2: 2 objects, success, then nothing proposed
        {"scene": "pile", "round_seed": 1, "objects_placed": ["a", "b", "c"], "executed": True, "success": True, "outcome": "success"},
        {"scene": "pile", "round_seed": 1, "objects_placed": ["a", "b", "c"], "executed": True, "success": True, "outcome": "success"},
        {"scene": "pile", "round_seed": 1, "objects_placed": ["a", "b", "c"], "executed": True, "success": False, "outcome": EMPTY},
        {"scene": "pile", "round_seed": 1, "objects_placed": ["a", "b", "c"], "executed": True, "success": False,
         "outcome": APPROACH_COLLISION},
        {"scene": "pile", "round_seed": 2, "objects_placed": ["d", "e"], "executed": True, "success": True, "outcome": "success"},
        {"scene": "pile", "round_seed": 2, "objects_placed": ["d", "e"], "executed": False, "success": False, "outcome": "no grasp"},
    ]
    s = summarize(rows)
    assert s["attempts"] == 5 and s["successes"] == 3 and s["objects"] == 5
    assert s["gsr"] == pytest.approx(3 / 5) and s["dr"] == pytest.approx(3 / 5)
    assert s["causes"] == {APPROACH_COLLISION: 1, EMPTY: 1, "no grasp": 1}


def test_the_same_seed_gives_the_same_record(sim_boxes):
    from graspkit.tasks.sim.planners import TrivialPlanner

    _, assets = sim_boxes
    records = []
    for _ in range(2):
        rec = Recorder(None)
        run_round(assets, TrivialPlanner("highest"), SimConfig(), "pile", seed=11, n_objects=2, recorder=rec)
        records.append([{k: v for k, v in r.items() if not k.endswith("_ms")} for r in rec.rows])
    assert records[0] == records[1] and records[0]
    assert all("grasp" in r for r in records[0] if r["executed"])


def test_trivial_planners_grasp_on_the_boxes(sim_boxes):
    from graspkit.tasks.sim.planners import TopDown, TrivialPlanner
    from sim.camera import camera_pose, render
    from sim.protocol import SensorInput

    _, assets = sim_boxes
    world, _, bodies = _world_with(assets, ("001_tall_box", 0.05, 0.0), ("002_flat_box", -0.06, 0.03))
    cfg = SimConfig()
    rng = np.random.default_rng(0)
    obs = render(world.posed_meshes(), cfg.camera, camera_pose(cfg.camera, "overhead"), rng)
    assert set(np.unique(obs.labels)) == {0, *[b.uid for b in bodies]}
    sensor = SensorInput(obs.rgb, obs.depth, obs.K, obs.T_world_camera)
    (g,) = TrivialPlanner("highest").plan(sensor, rng)
    # the tall box's top (10 cm), grasp_depth below it, straight down
    assert g.T_world_grasp[:3, 3] == pytest.approx([0.05, 0.0, 0.1 - TopDown().grasp_depth], abs=0.03)
    assert g.T_world_grasp[:3, 2] == pytest.approx([0, 0, -1])
    # random: a point on one of the boxes, its grasp depth below that box's top (the flat box's 4 cm top
    # is above the fingertips' floor, so no clamp hides a wrong height)
    tops = {"001_tall_box": 0.10, "002_flat_box": 0.04}
    for _ in range(5):
        (g,) = TrivialPlanner("random").plan(sensor, rng)
        p = g.T_world_grasp[:3, 3]
        on = [b for b in bodies if np.all(np.abs(p[:2] - world.pose(b.uid)[:2, 3]) <= [0.045, 0.045])]
        assert len(on) == 1, p
        assert p[2] == pytest.approx(tops[on[0].name] - TopDown().grasp_depth, abs=0.008)
    world.close()


def test_puma560_reaches_the_workspace_and_not_beyond():
    from perception.puma560 import Puma560Reach, _robot

    cfg = SimConfig()
    reach = Puma560Reach(cfg.arm.T_world_base(), cfg.arm.flange_offset, cfg.gripper.tcp_offset)
    near = reach.solve(top_down_grasp(0.1, -0.1, 0.04, yaw=0.3))
    assert near["reachable"] and len(near["joints_deg"]) == 6
    robot = _robot(round(cfg.arm.flange_offset + cfg.gripper.tcp_offset, 6))
    T = robot.fkine(np.radians(near["joints_deg"])).A
    assert T == pytest.approx(reach.T_base_world @ top_down_grasp(0.1, -0.1, 0.04, yaw=0.3), abs=1e-4)  # joints to 0.001 deg
    assert all(lo <= q <= hi for q, lo, hi in zip(np.radians(near["joints_deg"]), *robot.qlim))
    assert not reach(top_down_grasp(2.0, 0.0, 0.04))


def test_sim_config_rejects_unknown_keys():
    with pytest.raises(GraspkitError, match="unknown sim.gripper setting"):
        SimConfig.from_dict({"gripper": {"max_openning": 0.1}})
    with pytest.raises(GraspkitError, match="noise"):
        SimConfig.from_dict({"camera": {"noise": "kinect"}})
    assert SimConfig.from_dict(None) == SimConfig()


def test_conf_sim_default_states_every_setting():
    """conf/sim/default.yaml lists every SimConfig field, with the dataclass's values."""
    from graspkit.tasks.sim.settings import read_sim_config

    assert read_sim_config() == SimConfig()


def test_an_export_that_gives_no_grasps_is_a_one_line_error(tmp_path):
    from graspkit.cli import main

    export = tmp_path / "text_export"
    export.mkdir()
    (export / "model.json").write_text(json.dumps({"task": "text", "artifact": "model.skops"}))
    line = one_line_error_in_process(main, "sim", f"planner={export}", "rounds=1", f"hydra.run.dir={tmp_path / 'run'}")
    assert "'text' export gives no grasps" in line
    line = one_line_error_in_process(main, "sim", "planner=nowhere/export", "rounds=1", f"hydra.run.dir={tmp_path / 'run'}")
    assert "unknown planner 'nowhere/export'" in line and "an export folder" in line


@pytest.mark.slow
def test_graspkit_sim_is_simulate_py(sim_boxes, tmp_path):
    """One front end: `graspkit sim` is simulate.py's Hydra app (the same --help, the same sweep)."""
    helps = [run_cli(*cmd, "--help") for cmd in (("simulate.py",), ("-m", "graspkit", "sim"))]
    assert all(h.returncode == 0 for h in helps) and helps[0].stdout == helps[1].stdout
    assert "simulate.py -m experiment=sim_vgn" in helps[0].stdout and "protocol: edge, strict, tools, vgn, vgn_checked" in helps[0].stdout
    folder, _ = sim_boxes
    proc = run_cli("-m", "graspkit", "sim", "-m", "planner=highest,random", "scene=packed,single", "rounds=1", "poses=1",
                   "objects=2", "meshes=train", f"meshes_dir={folder}", "puma560=true", f"hydra.sweep.dir={tmp_path}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs = sorted(p.name.split("_", 1)[1] for p in tmp_path.iterdir() if p.is_dir())
    assert jobs == ["highest_packed_0", "highest_single_0", "random_packed_0", "random_single_0"]
    (single,) = tmp_path.glob("*_highest_single_0")
    rows = read_records(single / "attempts.jsonl")
    assert len(rows) == 2 and all(r["scene"] == "single" and "unreachable_grasps" in r for r in rows)
    assert "| highest |" in (tmp_path / "sim_table.md").read_text() and "GIGA (HR)" in proc.stdout


@pytest.mark.slow
def test_simulate_hydra_job_and_summary(sim_boxes, tmp_path):
    folder, _ = sim_boxes
    proc = run_cli("simulate.py", "-m", "planner=highest", "scene=packed", "seed=0,1", "rounds=1", "objects=2",
                   "meshes=train", f"meshes_dir={folder}", "pictures=false", f"hydra.sweep.dir={tmp_path}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs = json.loads((tmp_path / "summary.json").read_text())
    assert sorted(j["seed"] for j in jobs) == [0, 1]
    assert "| highest |" in (tmp_path / "sim_table.md").read_text()
    for j in jobs:  # each job's metrics are its own records' counts
        (folder_,) = [p for p in tmp_path.iterdir() if p.is_dir() and p.name.endswith(f"_highest_packed_{j['seed']}")]
        rows = read_records(folder_ / "attempts.jsonl")
        assert j["attempts"] == sum(r["executed"] for r in rows) and j["successes"] == sum(r["success"] for r in rows)


def test_the_table_experiment_composes_locally_and_for_slurm():
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("simulate", overrides=["experiment=sim_grasp"], return_hydra_config=True)
        assert cfg.hydra.sweeper.params.planner.split(",")[-3:] == ["random_x8", "highest", "random"]
        assert "joblib" in cfg.hydra.launcher._target_ and cfg.meshes == "test"
        slurm = compose("simulate", overrides=["experiment=sim_grasp", "hydra/launcher=slurm"], return_hydra_config=True)
        assert "submitit" in slurm.hydra.launcher._target_
    assert SimConfig.from_dict(dict(cfg.sim)) == SimConfig()


def test_sim_overrides_are_checked(tmp_path):
    from graspkit.cli import main

    run = f"hydra.run.dir={tmp_path}"
    assert "Could not override 'sim.top_down.depth'" in one_line_error_in_process(main, "sim", "sim.top_down.depth=1", run)
    assert "unknown sim.top_down setting" in one_line_error_in_process(main, "sim", "+sim.top_down.depth=1", run)


def test_collision_check_ranks_grasps_whose_hand_lands_on_the_cloud_last():
    from graspkit.tasks.sim.planners import TopDown

    # a 5 x 5 cm box, 10 cm tall, as a cloud of its top face, on a table
    g = np.linspace(-0.025, 0.025, 11)
    top = np.array([[x, y, 0.10] for x in g for y in g])
    table = np.array([[x, y, 0.0] for x in np.linspace(-0.2, 0.2, 81) for y in np.linspace(-0.2, 0.2, 81)])
    cloud = np.vstack([top, table])
    td = TopDown()
    straddles = Grasp(top_down_grasp(0.0, 0.0, 0.095), 0.08, 0.5)  # the fingers pass either side of the box
    beside = Grasp(top_down_grasp(0.05, 0.0, 0.095), 0.08, 0.9)  # one finger lands on its top
    assert td.clear(straddles, cloud) and not td.clear(beside, cloud)
    assert td.keep_clear([beside, straddles], cloud) == [straddles, beside]
    assert TopDown(collision_check=False).keep_clear([beside, straddles], cloud) == [beside, straddles]
