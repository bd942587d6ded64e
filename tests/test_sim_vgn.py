"""VGN's benchmark (sim/vgn.py, sim/antipodal.py, protocol=vgn | vgn_checked | strict): real PyBullet
worlds with a box URDF in VGN's format and VGN's own object sets."""

import json

import numpy as np
import pytest

from sim.config import SimConfig
from sim.gripper import APPROACH_COLLISION, NOT_LIFTED, PREGRASP_COLLISION, SUCCESS
from sim.protocol import Grasp, Recorder, run_round
from tests.helpers import ROOT, run_cli, top_down_grasp

VGN = {"name": "vgn", "objects": "vgn", "hand": "panda", "allow_contact": True, "pregrasp_check": "vacuous",
       "lift": "vgn", "success": "vgn", "max_attempts": None}


def vgn_cfg(**protocol) -> SimConfig:
    return SimConfig.from_dict({"protocol": {**VGN, **protocol}, "camera": {"side_azimuth_deg": -90.0, "side_target_z": 0.05}})


@pytest.fixture(scope="module")
def box_urdfs(tmp_path_factory):
    """An object set in VGN's format: a 5 x 5 x 10 cm box (0.1 kg, friction 1) as URDF + .obj."""
    import open3d as o3d

    from sim.vgn import load_urdf_set

    folder = tmp_path_factory.mktemp("vgn_boxes")
    box = o3d.geometry.TriangleMesh.create_box(0.05, 0.05, 0.10)
    box.translate((-0.025, -0.025, -0.05))  # the link frame at the centre of mass, as VGN's meshes
    o3d.io.write_triangle_mesh(str(folder / "box.obj"), box)
    (folder / "box.urdf").write_text(
        '<?xml version="1.0"?><robot name="box"><link name="base_link">'
        '<contact><lateral_friction value="1.0"/></contact>'
        '<inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>'
        '<visual><geometry><mesh filename="box.obj"/></geometry></visual>'
        '<collision><geometry><mesh filename="box.obj"/></geometry></collision></link></robot>')
    return load_urdf_set(folder)


def _box_world(cfg, assets):
    from sim.protocol import make_world

    world, hand = make_world(cfg)
    world.load(assets["box"], [0.0, 0.0, 0.0505], [0, 0, 0, 1], 1.0)
    world.wait_for_rest()
    return world, hand


def test_contact_on_the_approach_is_allowed_under_vgn_and_a_failure_when_not(box_urdfs):
    grasp = top_down_grasp(0.03, 0.0, 0.06)  # the left finger lands on the box's top
    world, hand = _box_world(vgn_cfg(), box_urdfs)
    out = hand.execute(grasp)
    assert out.cause != APPROACH_COLLISION and out.contact_on_approach is True
    world.close()
    world, hand = _box_world(vgn_cfg(allow_contact=False), box_urdfs)
    assert hand.execute(grasp).cause == APPROACH_COLLISION
    world.close()


def test_vgns_pregrasp_check_passes_a_hand_inside_the_object_and_the_real_one_does_not(box_urdfs):
    grasp = top_down_grasp(0.0, 0.0, 0.02)  # 5 cm back along the approach the fingers are inside the box
    world, hand = _box_world(vgn_cfg(), box_urdfs)
    assert hand.execute(grasp).cause != PREGRASP_COLLISION
    world.close()
    world, hand = _box_world(vgn_cfg(name="vgn_checked", pregrasp_check="real"), box_urdfs)
    assert hand.execute(grasp).cause == PREGRASP_COLLISION
    world.close()


def test_the_panda_hand_lifts_the_box_and_the_lift_check_is_recorded(box_urdfs):
    world, hand = _box_world(vgn_cfg(), box_urdfs)
    out = hand.execute(top_down_grasp(0.0, 0.0, 0.08))
    assert out.cause == SUCCESS and out.lift_check is True and out.lowest_m > 0.05
    assert not world.bodies
    world.close()


def test_an_object_pivoting_on_the_table_fails_the_lift_check(tmp_path):
    """A 24 cm bar held at one end: its far end stays on the table (strict: a failure)."""
    import open3d as o3d

    from graspkit.tasks.sim.settings import CACHE
    from sim.config import ObjectConfig
    from sim.gripper import Gripper
    from sim.objects import load_asset
    from sim.world import World

    bar = o3d.geometry.TriangleMesh.create_box(0.24, 0.03, 0.03)
    bar.translate((-0.12, -0.015, 0))
    o3d.io.write_triangle_mesh(str(tmp_path / "bar.ply"), bar)
    world = World(SimConfig())
    gripper = Gripper(world)
    heavy = ObjectConfig(density=3000.0, max_mass=2.0)  # 0.65 kg: more torque than the fingers' friction holds
    world.add_object(load_asset(tmp_path / "bar.ply", heavy, CACHE), np.eye(3), [0, 0, 0.001])
    world.settle()
    out = gripper.execute(top_down_grasp(0.105, 0.0, 0.032, yaw=np.pi / 2))
    assert out.cause == NOT_LIFTED and out.lift_check is False and out.lowest_m < 0.02
    assert len(world.bodies) == 1  # not removed
    world.close()


@pytest.mark.parametrize("kind,scale", [("packed", (0.7, 0.9)), ("pile", (0.8, 1.0))])
def test_vgn_scenes_place_their_objects_at_vgns_scales(kind, scale):
    from sim.protocol import make_world
    from sim.vgn import DATA, VGN_ORIGIN, VGN_SIZE, load_urdf_set

    assets = load_urdf_set(DATA / kind / "test")
    counts = []
    for seed in range(3):
        world, _ = make_world(vgn_cfg())
        info = world.generate(kind, assets, 5, seed)
        counts.append(len(info.objects))
        for uid, body in world.bodies.items():
            assert scale[0] <= body.scale <= scale[1] and body.name in assets
            xyz = np.asarray(world.p.getBasePositionAndOrientation(uid)[0]) + VGN_ORIGIN
            assert np.all(xyz >= 0) and np.all(xyz <= VGN_SIZE)  # at rest in VGN's workspace cube
        if kind == "packed":
            assert info.tries <= 12 or len(info.objects) == 5
        world.close()
    assert all(1 <= c <= 5 for c in counts) and max(counts) >= 3


def test_dex_noise_has_giga_statistics():
    from sim.camera import dex_noise

    rng = np.random.default_rng(0)
    flat = np.full((480, 640), 0.6, np.float32)
    factors, fields = [], []
    for _ in range(200):
        d = dex_noise(flat, rng).astype(np.float64)
        centre = d[100:380, 100:540]
        factors.append(np.median(centre) / 0.6)
        fields.append(centre.std())
    factors, fields = np.asarray(factors), np.asarray(fields)
    assert abs(factors.mean() - 1) < 0.006 and 0.025 < factors.std() < 0.038  # Gamma(1000, 0.001): std 0.0316
    with_field = fields > 1e-4
    assert 0.4 < with_field.mean() < 0.6  # the additive field in half the images
    # sigma 5 mm on the coarse grid; bilinear resizing keeps (2/3)^2 of its variance between grid points
    assert 0.003 < np.median(fields[with_field]) < 0.0037


def test_views_are_gigas_and_edges():
    from sim.camera import camera_pose

    cam = vgn_cfg().camera
    T = camera_pose(cam, "side")
    assert np.allclose(T[:3, 3], [0.0, -0.6 * np.sin(np.pi / 3), 0.05 + 0.6 * np.cos(np.pi / 3)], atol=1e-9)
    rng = np.random.default_rng(0)
    for _ in range(50):
        T = camera_pose(cam, "edge", rng)
        v = T[:3, 3] - [0, 0, 0.20]
        r = np.linalg.norm(v)
        theta = np.degrees(np.arccos(v[2] / r))
        assert 0.6 <= r <= 0.75 and 45 <= theta <= 60 and v[1] >= -1e-9  # azimuth in [0, pi]
        assert np.allclose(T[:3, 2], -v / r)  # looking at the target


def test_the_antipodal_samplers_grasps_on_a_box_are_antipodal_and_collision_free(box_urdfs):
    from sim.antipodal import AntipodalPlanner, hand_points
    from sim.camera import camera_pose, render
    from sim.protocol import SensorInput

    cfg = vgn_cfg()
    world, hand = _box_world(cfg, box_urdfs)
    rng = np.random.default_rng(0)
    obs = render(world.posed_meshes(), cfg.camera, camera_pose(cfg.camera, "side"), rng, noise="none")
    grasps = AntipodalPlanner().plan(SensorInput(obs.rgb, obs.depth, obs.K, obs.T_world_camera), rng)
    assert grasps
    box = world.pose(list(world.bodies)[0])
    half = np.array([0.025, 0.025, 0.05])
    for g in grasps:
        x = g.T_world_grasp[:3, 0]
        along = np.abs(box[:3, :3].T @ x)  # the closing axis in the box's frame
        assert along[:2].max() > np.cos(np.radians(30))  # across a pair of opposite 5 cm faces
        pts = hand_points(sweep=0.0) @ g.T_world_grasp[:3, :3].T + g.T_world_grasp[:3, 3]
        local = (pts - box[:3, 3]) @ box[:3, :3]
        # no hand point inside the box
        assert not np.any(np.all(np.abs(local) < half - 0.001, axis=1))
        assert pts[:, 2].min() > 0.0  # nor under the table
    out = hand.execute(grasps[0].T_world_grasp)
    assert out.cause == SUCCESS and out.lift_check
    world.close()


class TinyPlanner:
    """A user's planner, defined outside graspkit: straight down onto the highest reading."""

    name, view = "tiny", "side"

    def plan(self, sensor, rng):
        from sim.top_down import valid_points

        pts = valid_points(sensor)
        pts = pts[(np.abs(pts[:, 0]) < 0.13) & (np.abs(pts[:, 1]) < 0.13)]
        if not len(pts):
            return []
        top = pts[np.argmax(pts[:, 2])]
        return [Grasp(top_down_grasp(top[0], top[1], top[2] - 0.02), 0.08, 1.0)]


def test_any_planner_by_import_path_runs_a_round(box_urdfs, tmp_path):
    from graspkit.tasks.sim.planners import load_planner
    from sim.protocol import read_records

    planner = load_planner("tests.test_sim_vgn:TinyPlanner")
    rec = Recorder(tmp_path / "attempts.jsonl")
    summary = run_round(box_urdfs, planner, vgn_cfg(), "packed", seed=1, n_objects=2, recorder=rec)
    rows = read_records(tmp_path / "attempts.jsonl")
    assert summary["attempts"] >= 1 and rows[0]["planner"] == "tiny" and rows[0]["protocol"] == "vgn"
    assert all("lift_check" in r for r in rows if r["executed"])


def test_bad_planner_specs_are_one_line_errors():
    from graspkit.errors import GraspkitError
    from graspkit.tasks.sim.planners import load_planner

    with pytest.raises(GraspkitError, match="cannot import"):
        load_planner("no_such_pkg.mod:Planner")
    with pytest.raises(GraspkitError, match="no plan"):
        load_planner("collections:OrderedDict")


def test_the_vgn_table_composes_and_every_protocol_reads():
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("simulate", overrides=["experiment=sim_vgn"], return_hydra_config=True)
        cells = cfg.hydra.sweeper.params.cell.split(",")
        assert len(cells) == 11 and "strict_single" in cells and {"edge_packed", "edge_pile"} <= set(cells) and int(cfg.rounds) >= 40
        for cell in cells:
            job = compose("simulate", overrides=[f"cell={cell}"])
            sim = SimConfig.from_dict(dict(job.sim))
            assert sim.protocol.name == cell.rsplit("_", 2)[0] if cell != "strict_single" else sim.protocol.name == "strict"
        checked = compose("simulate", overrides=["protocol=vgn_checked"])
        assert checked.sim.protocol.pregrasp_check == "real" and checked.sim.protocol.allow_contact
        slurm = compose("simulate", overrides=["experiment=sim_vgn", "hydra/launcher=slurm"], return_hydra_config=True)
        assert "submitit" in slurm.hydra.launcher._target_


def test_vgn_table_puts_the_published_rows_beside_ours():
    from graspkit.tasks.sim.vgn_table import vgn_table

    jobs = [{"planner": "antipodal", "protocol": p, "view": v, "scene": s, "seed": k, "gsr": 0.8, "dr": 0.7,
             "lifted_share": 0.9, "rounds_run": 2} for p in ("vgn", "vgn_checked") for v in ("side", "edge")
            for s in ("packed", "pile") for k in (0, 1)]
    jobs.append({"planner": "antipodal", "protocol": "strict", "scene": "single", "seed": 0, "gsr": 0.5, "dr": 0.5})
    jobs += [{"planner": "antipodal", "protocol": "edge", "view": "edge", "scene": s, "seed": 0, "gsr": 0.6, "dr": 0.5,
              "lifted_share": 1.0, "rounds_run": 2} for s in ("packed", "pile")]
    jobs.append({**jobs[-1], "tag": "VGN's approach", "gsr": 0.1})  # an ablation job: not in the table
    text = vgn_table(jobs)
    assert "| antipodal | vgn / edge | 80.0 ± 0.0 | 70.0 ± 0.0 | 90.0 ± 0.0 |" in text
    row = [ln for ln in text.splitlines() if ln.startswith("| antipodal | vgn / edge |")][0].split(" | ")
    head = text.splitlines()[0].split(" | ")
    assert row[head.index("Edge packed GSR")] == "60.0" and row[head.index("Edge pile GSR")] == "60.0"
    assert row[head.index("VGN's physics, Edge's view packed GSR")] == "80.0 ± 0.0"
    orbit = [ln for ln in text.splitlines() if ln.startswith("| OrbitGrasp †")][0].split(" | ")
    assert orbit[head.index("Edge packed GSR")] == "98.3" and orbit[head.index("VGN's physics, Edge's view packed GSR")] == ""
    assert "| antipodal | vgn_checked |" in text and "EquiIGD †" in text and "OrbitGrasp †" in text
    assert "no shake" in text and "shake test" not in text
    assert text.rstrip().endswith("not ours.") and "2 rounds x 2 seeds" in text


@pytest.mark.slow
def test_one_vgn_job_by_name(tmp_path):
    proc = run_cli("simulate.py", "planner=tests.test_sim_vgn:TinyPlanner", "protocol=vgn", "scene=packed", "view=edge",
                   "rounds=1", "seed=0", "meshes=train", "pictures=false", f"hydra.run.dir={tmp_path}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert {"gsr", "dr", "lifted_share"} <= set(m) and m["protocol"] == "vgn" and m["view"] == "edge"
    assert m["object_set"] == "vgn packed/train"


def test_a_planner_config_with_a_target_and_vgn_object_sets():
    from omegaconf import OmegaConf

    from graspkit.errors import GraspkitError
    from graspkit.tasks.sim.benchmark import make_planner
    from graspkit.tasks.sim.object_sets import object_set

    cfg = OmegaConf.create({"planner": {"_target_": "tests.test_sim_vgn.TinyPlanner"}, "planners": {}, "view": "edge"})
    planner = make_planner(cfg, vgn_cfg())
    assert isinstance(planner, TinyPlanner) and planner.view == "edge"
    assets, _ = object_set(vgn_cfg(), "pile", "test", ROOT / "data" / "ycb_meshes")
    assert len(assets) == 40
    with pytest.raises(GraspkitError, match="packed or pile"):
        object_set(vgn_cfg(), "single", "test", ROOT / "data" / "ycb_meshes")


def test_the_tuning_script_gets_each_protocols_settings():
    from graspkit.errors import GraspkitError
    from scripts.tune_antipodal import protocol_config

    checked = protocol_config("vgn_checked")
    assert checked.protocol.pregrasp_check == "real" and checked.protocol.allow_contact and checked.protocol.hand == "panda"
    assert checked.camera.side_azimuth_deg == -90.0 and protocol_config("strict") == SimConfig()
    with pytest.raises(GraspkitError, match="protocol/vgnn"):
        protocol_config("vgnn")
