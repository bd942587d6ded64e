"""6-DoF grasps: the physics labels (sim/labels6d.py), the TSDF rebuilt from a record, the net's
targets and augmentation, VGN's selection, and the export's bad inputs. The net's forward,
backward, export and parity: tests/test_contract.py (model=vgn)."""

import json

import numpy as np
import pytest

from perception.errors import GraspkitError
from tests.helpers import ROOT, run_cli

SMOKE = ROOT / "data" / "grasp6d" / "labels_smoke"
EXAMPLE = ROOT / "data" / "grasp6d" / "examples" / "packed_train_0.npz"


@pytest.fixture(scope="module")
def sim_setup():
    from graspkit.tasks.sim.settings import protocol_config
    from sim.labels6d import Labels6DConfig, object_sets

    lc = Labels6DConfig(scenes_per_shard=1, candidates=6, points=48, max_objects=2)  # small scenes: quick to settle
    return lc, protocol_config("vgn_checked"), object_sets()


def test_the_label_experiment_composes_for_one_machine_and_slurm(sim_setup, tmp_path):
    from hydra import compose, initialize_config_dir

    import graspkit.config  # noqa: F401  (the config resolvers)
    from sim.labels6d import generate

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("simulate", overrides=["experiment=labels6d"])
        slurm = compose("simulate", overrides=["experiment=labels6d", "hydra/launcher=slurm"], return_hydra_config=True)
    assert cfg.mode == "labels6d" and cfg.sim.protocol.name == "vgn_checked" and cfg.sim.protocol.pregrasp_check == "real"
    assert cfg.labels6d.folder.endswith("data/grasp6d/labels") and "submitit" in slurm.hydra.launcher._target_
    from sim.config import SimConfig

    with pytest.raises(GraspkitError, match="VGN's sets run under protocol=vgn_checked"):
        generate(tmp_path / "strict", range(1), SimConfig(), sim_setup[0], progress=False)


def test_a_shard_is_deterministic_per_seed_and_resumes(sim_setup, tmp_path):
    from dataclasses import asdict

    from sim.labels6d import generate, read_scenes

    lc, cfg, _ = sim_setup
    base = cfg
    a = generate(tmp_path / "a", range(1), base, lc, seed=3, n_jobs=1, progress=False)
    b = generate(tmp_path / "b", range(1), base, lc, seed=3, n_jobs=1, progress=False)
    assert read_scenes(tmp_path / "a") == read_scenes(tmp_path / "b")
    assert a["shards"]["shard_00000.npz"]["grasps"] == len(read_scenes(tmp_path / "a")[0]["grasps"]) > 0
    first = (tmp_path / "a" / "shard_00000.npz").stat().st_mtime_ns
    resumed = generate(tmp_path / "a", range(2), base, lc, seed=3, n_jobs=1, progress=False)
    assert sorted(resumed["shards"]) == ["shard_00000.npz", "shard_00001.npz"]
    assert (tmp_path / "a" / "shard_00000.npz").stat().st_mtime_ns == first  # kept, not redone
    other = dict(asdict(lc), candidates=7)
    from sim.labels6d import Labels6DConfig

    with pytest.raises(GraspkitError, match="other settings"):
        generate(tmp_path / "a", range(1), base, Labels6DConfig.from_dict(other), seed=3, n_jobs=1, progress=False)


def test_the_tsdf_comes_back_from_a_record(sim_setup):
    from sim.labels6d import label_scene, object_names, pack, scene_tsdf, unpack

    lc, cfg, sets = sim_setup
    record = label_scene(sets, cfg, lc, seed=5, grid_resolution=40)
    names = object_names()
    [again] = unpack(pack([record], names), names)  # through the shard file's arrays
    assert again["seed"] == 5 and len(again["objects"]) == len(record["objects"]) >= 1
    rebuilt = scene_tsdf(again, cfg, sets)
    assert rebuilt.shape == (40, 40, 40) and (rebuilt > 0).sum() > 500
    np.testing.assert_array_equal(rebuilt, record["_grid"])
    for g, h in zip(record["grasps"], again["grasps"]):
        np.testing.assert_allclose(h["T_world_grasp"], g["T_world_grasp"], atol=1e-6)
        assert (g["success"], g["cause"], g["source"]) == (h["success"], h["cause"], h["source"])


def test_the_depth_draw_moves_only_the_uniform_candidates_along_their_approach(sim_setup):
    """depth_jitter (VGN's depth draw): the same scene and candidates, the uniform ones moved along
    their own approach by a depth within the range, the sampler's best ones where they were."""
    from dataclasses import replace

    from sim.labels6d import label_scene

    lc, cfg, sets = sim_setup
    plain = label_scene(sets, cfg, lc, seed=5)["grasps"]
    moved = label_scene(sets, cfg, replace(lc, depth_jitter=(-0.04, 0.02)), seed=5)["grasps"]
    assert [g["source"] for g in plain] == [g["source"] for g in moved] and "uniform" in [g["source"] for g in plain]
    for a, b in zip(plain, moved):
        Ta, Tb = np.asarray(a["T_world_grasp"]), np.asarray(b["T_world_grasp"])
        np.testing.assert_array_equal(Ta[:3, :3], Tb[:3, :3])
        d = (Tb[:3, 3] - Ta[:3, 3]) @ Ta[:3, 2]
        np.testing.assert_allclose(Tb[:3, 3], Ta[:3, 3] + d * Ta[:3, 2], atol=1e-9)
        assert (d == 0.0) if a["source"] == "best" else (-0.04 <= d <= 0.02 and d != 0.0)


def test_targets_and_quarter_turns_agree():
    from scipy.spatial.transform import Rotation

    from perception.grasp6d import rotate_quarter, targets, voxel_centre, voxel_of
    from sim.labels6d import read_scenes

    scene = read_scenes(SMOKE)[0]
    t = targets(scene["grasps"], "vgn")
    assert len(t.label) == len(scene["grasps"]) and set(np.unique(t.label)) <= {0.0, 1.0}
    # the two quaternions are one grasp: a half turn about its approach apart
    R0, R1 = Rotation.from_quat(t.quats[:, 0]).as_matrix(), Rotation.from_quat(t.quats[:, 1]).as_matrix()
    np.testing.assert_allclose(R1[:, :, 2], R0[:, :, 2], atol=1e-5)
    np.testing.assert_allclose(R1[:, :, 0], -R0[:, :, 0], atol=1e-5)
    grid = np.random.default_rng(0).random((40, 40, 40)).astype(np.float32)
    turn = Rotation.from_rotvec([0, 0, np.pi / 2])
    g1, t1 = rotate_quarter(grid, t, 1)
    for i in range(len(t.label)):  # what the grid holds at a grasp's voxel moves with the grasp
        assert g1[tuple(t1.idx[i])] == grid[tuple(t.idx[i])]
    # and the voxel is where the turned grasp point lies (about the workspace centre, z up)
    p = voxel_centre(t.idx)
    np.testing.assert_array_equal(voxel_of(turn.apply(p)), t1.idx)
    np.testing.assert_allclose((turn * Rotation.from_quat(t.quats[:, 0])).as_matrix(), Rotation.from_quat(t1.quats[:, 0]).as_matrix(), atol=1e-5)
    g4, t4 = rotate_quarter(*rotate_quarter(grid, t, 3), 1)
    np.testing.assert_array_equal(g4, grid)
    np.testing.assert_array_equal(t4.idx, t.idx)


def test_a_labelled_grasp_comes_back_from_its_voxel():
    """targets put a grasp at VGN's TCP voxel (in front of the surface, where VGN's mask keeps it);
    decode turns that voxel back into the grasp: the same pads' middle within a voxel."""
    from perception.grasp6d import TCP_BACK, DecodeConfig, decode, targets, voxel_centre
    from perception.tsdf import WORKSPACE
    from sim.labels6d import read_scenes
    from sim.vgn import FLANGE_TO_GRASP, FLANGE_TO_VGN_TCP

    assert TCP_BACK == round(FLANGE_TO_GRASP - FLANGE_TO_VGN_TCP, 4)
    grasp = next(g for g in read_scenes(SMOKE)[0]["grasps"] if g["success"])
    T = np.asarray(grasp["T_world_grasp"])
    t = targets([grasp])
    np.testing.assert_allclose(voxel_centre(t.idx[0]), T[:3, 3] - TCP_BACK * T[:3, 2], atol=WORKSPACE / 40)
    quality, width = np.zeros((40, 40, 40), np.float32), np.full((40, 40, 40), 4.0, np.float32)
    rotation = np.zeros((4, 40, 40, 40), np.float32)
    quality[tuple(t.idx[0])] = 1.0
    rotation[(slice(None), *t.idx[0])] = t.quats[0, 0]
    [found] = decode(np.full((40, 40, 40), 0.7, np.float32), quality, rotation, width, DecodeConfig(sigma=0.0, threshold=0.5))
    np.testing.assert_allclose(found["rotation"], T[:3, :3], atol=1e-4)
    assert np.linalg.norm(found["position"] - T[:3, 3]) <= np.sqrt(3) / 2 * WORKSPACE / 40


def test_selection_keeps_peaks_above_the_threshold_best_first():
    from perception.grasp6d import DecodeConfig, decode

    grid = np.zeros((40, 40, 40), np.float32)
    grid[:, :, :8] = 0.2  # inside the table (tsdf < 0): never a grasp
    grid[:, :, 8:12] = 0.8  # free space just above its surface
    quality = np.zeros((40, 40, 40), np.float32)
    quality[10, 10, 9], quality[30, 30, 10], quality[11, 10, 9], quality[20, 20, 3] = 0.97, 0.99, 0.96, 1.0
    rotation = np.zeros((4, 40, 40, 40), np.float32)
    rotation[3] = 1.0
    width = np.full((40, 40, 40), 4.0, np.float32)
    cfg = DecodeConfig(sigma=0.01, threshold=0.9)
    found = decode(grid, quality, rotation, width, cfg)
    assert [g["voxel"] for g in found] == [[30, 30, 10], [10, 10, 9]]  # inside the table: no; NMS drops [11,10,9]
    assert found[0]["score"] > found[1]["score"] and abs(found[0]["width"] - 0.03) < 1e-6
    width[30, 30, 10] = 12.0  # wider than the hand opens: no grasp there
    assert [g["voxel"] for g in decode(grid, quality, rotation, width, cfg)] == [[10, 10, 9]]


@pytest.fixture(scope="module")
def export(tmp_path_factory):
    """A grasp6d export trained for one epoch on the smoke labels (train.py's own path)."""
    from tests.helpers import compose_train
    from graspkit import registry
    from graspkit.training import train

    out = tmp_path_factory.mktemp("grasp6d_run")
    cfg = compose_train(out, "task=grasp6d", *registry.get("grasp6d").smoke, "trainer.max_epochs=1", "logger=none")
    train(cfg)
    return out / "export"


@pytest.mark.slow
def test_predict_gives_ranked_6dof_grasps_and_a_picture(export, tmp_path):
    import graspkit

    meta = json.loads((export / "model.json").read_text())
    assert meta["final_fit"]["refit"] is False  # refit: false exports the validated net, no second training
    p = graspkit.load_export(export)
    result = p.predict_input("depth", str(EXAMPLE), {"top_k": 3})
    assert len(result["grasps"]) <= 3 and 0.0 <= result["best_quality"] <= 1.0
    for g in result["grasps"]:
        assert set(g) >= {"world", "camera", "score", "width_m"} and len(g["world"]["quaternion_xyzw"]) == 4
    [path] = p.save(result, tmp_path, "view")
    assert path.is_file() and path.stat().st_size > 1000


@pytest.mark.slow
def test_bad_views_are_one_line_errors(export, tmp_path):
    import graspkit

    p = graspkit.load_export(export)
    with np.load(EXAMPLE) as z:
        depth, K, T = z["depth"], z["K"], z["T_world_camera"]
    np.savez(tmp_path / "cube.npz", depth=np.stack([depth, depth]), K=K, T_world_camera=T)
    np.savez(tmp_path / "no_k.npz", depth=depth, T_world_camera=T)
    away = T.copy()
    away[:3, 3] += [5.0, 0.0, 0.0]  # the camera 5 m off: nothing of the workspace in view
    np.savez(tmp_path / "away.npz", depth=depth, K=K, T_world_camera=away)
    np.save(tmp_path / "d.npy", depth)
    (tmp_path / "cam.json").write_text(json.dumps({"T_world_camera": T.tolist()}))
    for value, options, message in ((tmp_path / "cube.npz", {}, "H x W"), (tmp_path / "no_k.npz", {}, "missing K"),
                                    (tmp_path / "away.npz", {}, "empty TSDF"), (tmp_path / "d.npy", {}, "--camera"),
                                    (tmp_path / "d.npy", {"camera": str(tmp_path / "cam.json")}, "needs K")):
        with pytest.raises(GraspkitError, match=message):
            p.predict_input("depth", str(value), options)


@pytest.mark.slow
def test_predict_cli_takes_a_depth_view(export, tmp_path):
    with np.load(EXAMPLE) as z:
        np.save(tmp_path / "d.npy", z["depth"])
        (tmp_path / "camera.json").write_text(json.dumps({"K": z["K"].tolist(), "T_world_camera": z["T_world_camera"].tolist()}))
    proc = run_cli("predict.py", str(export), "--depth", str(tmp_path / "d.npy"), "--camera", str(tmp_path / "camera.json"),
                   "--json", "--out", str(tmp_path / "pics"))
    assert proc.returncode == 0, proc.stderr
    assert "grasps" in json.loads(proc.stdout) and list((tmp_path / "pics").glob("*.png"))
    bad = run_cli("predict.py", str(export), "--image", str(ROOT / "data/cornell/01/pcd0101r.png"))
    assert bad.returncode != 0 and len(bad.stderr.strip().splitlines()) == 1 and "grasp6d" in bad.stderr


@pytest.mark.slow
def test_model_server_takes_a_depth_view(export):
    """graspkit serve on a grasp6d export: a .npz view, or a .npy depth with its camera; bad ones as 4xx."""
    import io

    from graspkit.serve_client import LocalServer

    view = EXAMPLE.read_bytes()
    with np.load(EXAMPLE) as z:
        buf = io.BytesIO()
        np.save(buf, z["depth"])
        camera = json.dumps({"K": z["K"].tolist(), "T_world_camera": z["T_world_camera"].tolist()})
    with LocalServer(export) as s:
        status, body = s.post_file("depth", "view.npz", view)
        assert status == 200, body
        assert "grasps" in body["result"]
        status, again = s.post_file("depth", "depth.npy", buf.getvalue(), {"camera": camera})
        assert status == 200 and again["result"]["best_quality"] == body["result"]["best_quality"]
        bad = [s.post_file("depth", "depth.npy", buf.getvalue()), s.post_file("depth", "depth.txt", b"1 2"),
               s.post_json({"text": "a mug"})]
        assert [b[0] for b in bad] == [422, 415, 400], bad
    assert s.returncode == 0 and "Traceback" not in s.log


@pytest.mark.slow
def test_the_benchmark_plans_with_a_grasp6d_export(export):
    """simulate.py planner=EXPORT: the net's grasps as 6-DoF world poses from the protocol's side view."""
    from graspkit.tasks.sim.planners import Grasp6DPlanner, load_planner
    from graspkit.tasks.sim.settings import protocol_config
    from sim.camera import camera_pose, render
    from sim.labels6d import object_sets
    from sim.protocol import SensorInput
    from sim.vgn import DATA, VGNWorld

    planner = load_planner(str(export))
    assert isinstance(planner, Grasp6DPlanner) and planner.view == "side" and planner.name == "vgn net, trained here"
    cfg = protocol_config("vgn_checked")
    world = VGNWorld(cfg, DATA / "setup")
    try:
        world.generate("packed", object_sets()["packed"], 3, 11)
        rng = np.random.default_rng(0)
        obs = render(world.posed_meshes(), cfg.camera, camera_pose(cfg.camera, "side", rng), rng, noise="dex")
    finally:
        world.close()
    with pytest.raises(GraspkitError, match="unknown setting"):
        planner.set_decode({"treshold": 0.5})
    # a one-epoch net: every peak, whatever its opening (simulate.py +decode.threshold=...)
    planner.set_decode({"threshold": 0.0, "min_width": -1e9, "max_width": 1e9})
    assert planner.name == "vgn net, trained here (max_width 1000000000.0, min_width -1000000000.0, threshold 0.0)"
    grasps = planner.plan(SensorInput(obs.rgb, obs.depth, obs.K, obs.T_world_camera), rng)
    assert 1 <= len(grasps) <= planner.predictor.decode_cfg.max_grasps
    for g in grasps:
        R = g.T_world_grasp[:3, :3]
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-4)
        assert np.all(np.abs(g.T_world_grasp[:2, 3]) <= 0.15) and 0.0 <= g.width <= 0.08
    assert [g.score for g in grasps] == sorted((g.score for g in grasps), reverse=True)


SCORER = ROOT / "data" / "grasp6d" / "scorer_export"  # the trained grasp scorer (python train.py experiment=grasp6d_scorer)


def _box_urdf(folder, size=(0.05, 0.06, 0.10), mass=0.1):
    """A box object as VGN's are written: a URDF with its mesh (a box no label scene has)."""
    hx, hy, hz = (s / 2 for s in size)
    corners = [(x, y, z) for x in (-hx, hx) for y in (-hy, hy) for z in (-hz, hz)]
    faces = [(1, 2, 4), (1, 4, 3), (5, 7, 8), (5, 8, 6), (1, 5, 6), (1, 6, 2),
             (3, 4, 8), (3, 8, 7), (1, 3, 7), (1, 7, 5), (2, 6, 8), (2, 8, 4)]
    (folder / "box.obj").write_text("".join(f"v {x} {y} {z}\n" for x, y, z in corners)
                                    + "".join(f"f {a} {b} {c}\n" for a, b, c in faces))
    (folder / "test_box.urdf").write_text(
        f'<?xml version="1.0"?><robot name="test_box"><link name="base_link">'
        f'<contact><lateral_friction value="1.0"/></contact>'
        f'<inertial><mass value="{mass}"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>'
        f'<visual><geometry><mesh filename="box.obj"/></geometry></visual>'
        f'<collision><geometry><box size="{size[0]} {size[1]} {size[2]}"/></geometry></collision>'
        f'</link></robot>')
    return size


@pytest.mark.slow
def test_the_grasp_scorer_lifts_a_single_box(tmp_path):
    """graspkit's 6-DoF planner (the trained grasp scorer, planner=scorer) plans on one box standing
    on VGN's table (GIGA's side view); its best grasp executes with VGN's hand and lifts the box
    (the lift check, not only VGN's rule). VGN's volumetric net (data/grasp6d/export) failed this:
    a finger touched the box on the way down (docs/experiments/grasp6d.md)."""
    from graspkit.tasks.sim.planners import load_planner
    from graspkit.tasks.sim.settings import protocol_config
    from sim.camera import camera_pose, render, view_noise
    from sim.protocol import SensorInput
    from sim.vgn import DATA, PandaHand, VGNWorld, load_urdf_set

    size = _box_urdf(tmp_path)
    [box] = load_urdf_set(tmp_path).values()
    planner = load_planner(str(SCORER))
    cfg = protocol_config("vgn_checked")
    world = VGNWorld(cfg, DATA / "setup")
    try:
        world.load(box, (0.01, -0.02, size[2] / 2 + 0.002), (0.0, 0.0, 0.38, 0.925), 1.0)
        world.wait_for_rest()
        rng = np.random.default_rng(3)
        obs = render(world.posed_meshes(), cfg.camera, camera_pose(cfg.camera, "side", rng), rng,
                     table_half=0.5, noise=view_noise(cfg.camera, "side"))
        grasps = planner.plan(SensorInput(obs.rgb, obs.depth, obs.K, obs.T_world_camera), rng)
        assert grasps, "no grasp planned on a single box"
        out = PandaHand(world, DATA / "panda" / "hand.urdf").execute(grasps[0].T_world_grasp, grasps[0].width)
    finally:
        world.close()
    assert out.success and out.lift_check, out


def test_the_datamodule_reads_several_label_folders_with_distinct_scenes(tmp_path):
    from datamodules.grasp6d import Grasp6DDataModule

    one = Grasp6DDataModule(root=[str(SMOKE)], max_scenes=2, jobs=1, cache_dir=str(tmp_path))
    one.setup()
    assert len(one.inputs) == len(one.targets) == len(set(one.groups.tolist())) == 2
    assert one.card()["folders"] == ["labels_smoke"]
    twice = Grasp6DDataModule(root=[str(SMOKE), str(SMOKE)], jobs=1, cache_dir=str(tmp_path))
    with pytest.raises(GraspkitError, match="also in an earlier label folder"):
        twice.setup()


def test_the_servers_stop_race_is_no_traceback_and_a_real_crash_is():
    """LitServe's worker monitor finding its process manager gone at Ctrl-C (a broken pipe) is a
    clean stop, so its traceback is dropped; any other crash of the monitor is still logged."""
    import logging

    import graspkit.serve  # noqa: F401  (installs the filter)

    log = logging.getLogger("litserve.server")

    def record(exc):
        try:
            raise exc
        except Exception:
            import sys

            return logging.LogRecord("litserve.server", logging.ERROR, __file__, 1, "Monitoring worker crashed", None,
                                     sys.exc_info())

    assert not all(f.filter(record(BrokenPipeError(32, "Broken pipe"))) for f in log.filters)
    assert all(f.filter(record(ValueError("a real bug"))) for f in log.filters)
