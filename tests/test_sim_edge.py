"""The Edge Grasp Network's protocol (protocol=edge, conf/protocol/edge.yaml): each of its quirks on a
tiny real world, and the benchmark as a library (graspkit.sim.run) with planners from everywhere."""

import numpy as np
import pytest

from graspkit.errors import GraspkitError
from sim.protocol import Grasp, Recorder, run_round
from tests.helpers import ROOT, top_down_grasp
from tests.test_sim_vgn import box_urdfs, vgn_cfg  # noqa: F401  (a VGN-format box set)

SCORER = ROOT / "data" / "grasp6d" / "scorer_export"
HAND_URDF_MASS = 0.81  # data/vgn_objects/panda/hand.urdf: the hand link's mass


@pytest.fixture(scope="module")
def edge():
    from graspkit.tasks.sim.settings import protocol_config

    return protocol_config("edge")


def _world(cfg, assets, xyz=(0.0, 0.0, 0.0505)):
    from sim.protocol import make_world

    world, hand = make_world(cfg)
    body = world.load(assets["box"], list(xyz), [0, 0, 0, 1], 1.0)
    world.wait_for_rest()
    return world, hand, body


def test_edges_world_steps_at_80_hz_with_100_iterations(edge, box_urdfs):
    world, _, _ = _world(edge, box_urdfs)
    params = world.p.getPhysicsEngineParameters()
    assert params["fixedTimeStep"] == pytest.approx(1 / 80) and params["numSolverIterations"] == 100
    world.close()


def test_every_body_edge_loads_weighs_half_a_kilo_with_friction_one(edge, box_urdfs):
    """The box's URDF says 0.1 kg: Edge's loader sets 0.5 kg and friction 1.0, the hand's base too."""
    for cfg, mass in ((edge, 0.5), (vgn_cfg(), 0.1)):
        world, hand, body = _world(cfg, box_urdfs)
        info = world.p.getDynamicsInfo(body.uid, -1)
        assert info[0] == pytest.approx(mass) and info[1] == pytest.approx(1.0)
        hand.reset(_above())
        assert world.p.getDynamicsInfo(hand.uid, -1)[0] == pytest.approx(0.5 if cfg is edge else HAND_URDF_MASS)
        if cfg is edge:
            for finger in (0, 1):
                d = world.p.getDynamicsInfo(hand.uid, finger)
                assert d[1] == pytest.approx(0.75) and d[7] == pytest.approx(0.05)  # lateral, spinning friction
            assert world.p.getConstraintInfo(hand.gear)[10] == pytest.approx(30.0)  # the gear's max force
        else:
            assert world.p.getConstraintInfo(hand.gear)[10] == pytest.approx(50.0)
        hand.remove()
        world.close()


def _above():
    from sim.vgn import to_vgn_tcp

    return to_vgn_tcp(top_down_grasp(0.0, 0.0, 0.25))


def test_edges_hand_drives_on_after_a_contact_where_vgns_stops(edge, box_urdfs):
    """The left finger lands on the box's top: VGN's approach stops there, Edge's drives on to the grasp pose."""
    from dataclasses import replace

    from sim.vgn import to_vgn_tcp

    grasp = top_down_grasp(0.03, 0.0, 0.06)
    target = to_vgn_tcp(grasp)[2, 3]
    reached, steps = {}, {}
    for approach in ("drive", "stop"):
        cfg = replace(edge, protocol=replace(edge.protocol, approach=approach))
        world, hand, _ = _world(cfg, box_urdfs)
        moved = hand.move_tcp_xyz
        hand.move_tcp_xyz = lambda *a, **k: steps.setdefault(approach, moved(*a, **k))  # the approach's steps
        hand.execute(grasp, on_phase=lambda name: reached.setdefault(approach, hand.tcp()[2, 3]) if name == "approach" else None)
        world.close()
    full = int(round((0.05 / 0.002))) * int((0.002 / 0.1) / edge.world.time_step)  # 5 cm in 2 mm steps
    assert steps["drive"] == full and steps["stop"] < full / 2  # VGN's stops at the box's top, Edge's pushes on
    assert reached["drive"] < reached["stop"] - 0.005 and reached["stop"] > target + 0.02


def test_edges_packed_scale_and_its_workspace_without_a_ceiling(edge):
    from sim.labels6d import object_sets
    from sim.protocol import make_world

    world, _ = make_world(edge)
    world.generate("packed", object_sets("edge")["packed"], 4, 3)
    assert world.bodies and all(0.7 <= b.scale <= 0.8 for b in world.bodies.values())
    uid = next(iter(world.bodies))
    world.p.resetBasePositionAndOrientation(uid, [0.0, 0.0, 0.40], [0, 0, 0, 1])  # above VGN's 0.3 m cube
    assert not world.outside(uid)
    world.close()
    world, _ = make_world(vgn_cfg())
    world.generate("packed", object_sets("vgn")["packed"], 4, 3)
    uid = next(iter(world.bodies))
    world.p.resetBasePositionAndOrientation(uid, [0.0, 0.0, 0.40], [0, 0, 0, 1])
    assert world.outside(uid)
    world.close()


class Shy:
    """Finds nothing on its first `misses` views, then grasps the highest reading."""

    name, view = "shy", "edge"

    def __init__(self, misses):
        self.misses, self.calls = misses, 0

    def plan(self, sensor, rng):
        from sim.types import valid_points

        self.calls += 1
        if self.calls <= self.misses:
            return []
        pts = valid_points(sensor)
        pts = pts[(np.abs(pts[:, 0]) < 0.13) & (np.abs(pts[:, 1]) < 0.13)]
        top = pts[np.argmax(pts[:, 2])]
        return [Grasp(top_down_grasp(top[0], top[1], top[2] - 0.02), 0.08, 1.0)]


def test_three_views_without_a_grasp_end_an_edge_round_one_ends_vgns(edge, box_urdfs):
    for cfg, misses, views, executed in ((edge, 10, 3, 0), (vgn_cfg(), 10, 1, 0), (edge, 2, 3, 1)):
        planner, rec = Shy(misses), Recorder(None)
        summary = run_round(box_urdfs, planner, cfg, "packed", seed=1, n_objects=1, recorder=rec, max_attempts=1)
        assert planner.calls == views and summary["attempts"] == executed
        assert summary["end"] == "no grasp" if not executed else summary["end"] in ("attempts", "cleared")
        assert [r["outcome"] for r in rec.rows][:2 if executed else views] == ["no grasp"] * (2 if executed else views)


def test_graspkit_sim_run_takes_a_planner_written_by_a_user():
    """The 20-line planner of docs/planner_api.md, defined here: the library runs it under two protocols."""
    import graspkit.sim

    class Highest:
        name, view = "highest reading", "side"

        def plan(self, sensor, rng):
            pts = graspkit.sim.valid_points(sensor)
            inside = (np.abs(pts[:, 0]) < 0.12) & (np.abs(pts[:, 1]) < 0.12) & (pts[:, 2] > 0.005)
            if not inside.any():
                return []
            top = pts[inside][np.argmax(pts[inside][:, 2])]
            T = np.eye(4)
            T[:3, :3] = [[1, 0, 0], [0, -1, 0], [0, 0, -1]]  # x closing, z straight down
            T[:3, 3] = top - [0, 0, 0.02]  # the pad middle 2 cm below the top
            return [graspkit.sim.Grasp(T, 0.08, 1.0)]

    for protocol in ("vgn", "edge"):
        result = graspkit.sim.run(Highest(), protocol=protocol, scene="packed", rounds=1, seed=0)
        m, rows = result.metrics, result.records
        assert m["protocol"] == protocol and m["planner"] == "highest reading" and m["rounds_run"] == 1
        assert m["attempts"] == sum(r["executed"] for r in rows) >= 1 and 0.0 <= m["gsr"] <= 1.0
        assert {r["protocol"] for r in rows} == {protocol} and len(result.rounds) == 1
    assert graspkit.sim.run(lambda sensor: [], protocol="edge", rounds=1).rounds[0]["views_without_grasp"] == 3


class Scorer:
    """The scorer export behind an import path (tests.test_sim_edge:Scorer)."""

    def __new__(cls):
        from graspkit.tasks.sim.planners import ScorerPlanner

        return ScorerPlanner(SCORER)


@pytest.mark.slow
def test_a_planner_by_key_import_path_or_export_folder_gives_the_same_records():
    import graspkit.sim

    timing = ("plan_ms", "exec_ms")
    runs = [graspkit.sim.run(spec, protocol="vgn", scene="packed", rounds=1, seed=0).records
            for spec in ("scorer", "tests.test_sim_edge:Scorer", str(SCORER))]
    clean = [[{k: v for k, v in r.items() if k not in timing} for r in rows] for rows in runs]
    assert clean[0] and clean[0] == clean[1] == clean[2]


def test_a_typo_in_a_protocol_world_or_planner_is_one_line():
    import graspkit.sim

    for kwargs, words in (({"protocol": "egde"}, "protocol/egde"),
                          ({"overrides": ["sim.protocol.objects=vgm"]}, "unknown world kind 'vgm'"),
                          ({"planner": "antipodl"}, "unknown planner 'antipodl'"),
                          ({"scene": "heap"}, "not 'heap'")):
        with pytest.raises(GraspkitError) as err:
            graspkit.sim.run(kwargs.pop("planner", "highest"), rounds=1, **kwargs)
        assert words in str(err.value) and "\n" not in str(err.value)


def test_the_planner_page_example_runs_as_it_stands(monkeypatch):
    """docs/planner_api.md's 20-line planner, executed from the page (with one round)."""
    import re

    page = (ROOT / "docs" / "planner_api.md").read_text()
    code = re.search(r"```python\n(.*?)```", page, re.S).group(1)
    assert len(code.split("class Highest")[1].split("result =")[0].strip().splitlines()) <= 20
    scope = {}
    exec(compile(code.replace("rounds=2", "rounds=1"), "planner_api.md", "exec"), scope)
    assert scope["result"].metrics["planner"] == "highest reading" and scope["result"].records


def test_the_quirk_ablation_table_gives_each_quirks_change_per_planner():
    from graspkit.tasks.sim.vgn_table import quirks_table, vgn_table

    def job(planner, tag, scene, gsr):
        return {"planner": planner, "protocol": "edge", "view": "edge", "scene": scene, "seed": 0, "gsr": gsr, "dr": gsr,
                "tag": tag, "rounds_run": 40}

    jobs = [job(p, t, s, g + (0.1 if p == "b" else 0.0)) for p in ("a", "b") for s in ("packed", "pile")
            for t, g in (("none: Edge's protocol", 0.9), ("VGN's fingers", 0.8))]
    text = quirks_table(jobs)
    assert "| a | none: Edge's protocol | 90.0 | 90.0 | 90.0 | 90.0 |  |  |" in text
    assert "| b | VGN's fingers | 90.0 | 90.0 | 90.0 | 90.0 | -10.0 / -10.0 | -10.0 / -10.0 |" in text
    assert "| a |" not in vgn_table(jobs + [{**job("c", None, "packed", 0.5), "tag": None}])  # tagged jobs stay out
