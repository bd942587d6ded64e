"""The learned grasp scorer's parts: the vectorised sampler, the voxel states (what no view saw),
the gripper frame, candidates rebuilt from a label record, the labels per rule, and the scorer
export's bad inputs. The net's forward, backward, export and parity: tests/test_contract.py
(model=grasp_scorer)."""

import numpy as np
import pytest

from perception.errors import GraspkitError
from tests.helpers import ROOT

SCORER_SMOKE = ROOT / "data" / "grasp6d" / "labels_scorer_smoke"
EXAMPLE = ROOT / "data" / "grasp6d" / "examples" / "packed_train_0.npz"


def _box_view(azimuth_deg: float, size=(0.06, 0.06, 0.10)):
    """A box on the table (graspkit's world: table top z = 0) seen by VGN's camera from one side,
    rendered without noise."""
    from perception.render import look_at
    from sim.camera import render
    from sim.config import CameraConfig

    hx, hy, hz = (v / 2 for v in size)
    V = np.array([(x, y, z + hz) for x in (-hx, hx) for y in (-hy, hy) for z in (-hz, hz)], float)
    F = np.array([(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
                  (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)])
    a = np.radians(azimuth_deg)
    eye = np.array([0.5 * np.cos(a), 0.5 * np.sin(a), 0.35])
    T = look_at(eye, np.array([0.0, 0.0, 0.05]))
    obs = render([(1, "box", V, F)], CameraConfig(), T, np.random.default_rng(0), table_half=0.5, noise="none")
    return obs.depth, obs.K, obs.T_world_camera


def _grasp(approach, closing, centre):
    z = np.asarray(approach, float) / np.linalg.norm(approach)
    x = np.asarray(closing, float) - np.dot(closing, z) * z
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    T[:3, 3] = centre
    return T


@pytest.fixture(scope="module")
def box_volumes():
    from perception.grasp_candidates import ViewVolume

    front = _box_view(0.0)
    back = _box_view(180.0)
    return ViewVolume([front]), ViewVolume([front, back])


def test_the_unseen_back_of_a_box_is_unknown_until_a_second_view_sees_it(box_volumes):
    from perception.grasp_candidates import OCCUPIED, UNKNOWN, sweep_states

    one, two = box_volumes
    # the box's far side (x < -2 cm, behind its visible face at x = +3 cm) from the camera at +x
    behind = np.array([[-0.045, 0.0, 0.05], [-0.045, 0.01, 0.08]])
    assert (one.states_at(behind) == UNKNOWN).all()
    assert (two.states_at(behind) != UNKNOWN).all()
    # a top-down grasp across the box in x: its far finger sweeps down past the unseen back face
    T = _grasp([0, 0, -1], [1, 0, 0], [0.0, 0.0, 0.085])
    s1, s2 = sweep_states(one, T[None]), sweep_states(two, T[None])
    assert s1.unknown[0] > s2.unknown[0] >= 0
    assert (two.state == OCCUPIED).sum() > (one.state == OCCUPIED).sum()  # the back face observed: behind it occupied


def test_the_vectorised_sampler_keeps_the_samplers_geometry(box_volumes):
    from perception.grasp_candidates import FINGER_Z, CandidateConfig, ViewVolume, sample, sweep_states

    one, _ = box_volumes
    cand = sample(one, np.random.default_rng(0), 800)
    assert len(cand) > 20
    R = cand.T[:, :3, :3]
    np.testing.assert_allclose(R @ R.transpose(0, 2, 1), np.broadcast_to(np.eye(3), R.shape), atol=1e-9)
    assert np.all(cand.width <= 0.08 + 1e-9) and np.all(cand.points_between >= one.cfg.min_points)
    # the closing region holds the points: the pad middle lies within reach of the cloud
    d, _ = one.tree.query(cand.T[:, :3, 3])
    assert np.all(d < 0.04 + FINGER_Z[1])
    # approaches within the cone of their surface normal: not all along it
    cone = CandidateConfig(cone_deg=0.0)
    along = sample(ViewVolume([_box_view(0.0)], cone), np.random.default_rng(0), 400)
    assert len(along) and np.isclose(np.abs(along.T[:, 0, 2]).max(), 1.0, atol=0.2)
    sweep = sweep_states(one, cand.T)
    assert sweep.collides.any() and (~sweep.collides).any()


def test_the_gripper_frame_round_trips_and_the_half_turn_is_the_same_grasp(box_volumes):
    from perception.grasp_candidates import CandidateConfig, crops, encode, half_turn, sample, to_gripper, to_world

    one, _ = box_volumes
    cand = sample(one, np.random.default_rng(1), 200)
    p = np.random.default_rng(2).normal(size=(50, 3)) * 0.05
    for T in cand.T[:5]:
        np.testing.assert_allclose(to_world(T, to_gripper(T, p)), p, atol=1e-12)
    x = encode(crops(one, cand.take(np.arange(4)), [[0, k] for k in range(4)]))
    assert encode(crops(one, cand.take(np.arange(0)), np.zeros((0, 2), int))).shape == (0, x.shape[1])  # no candidate
    turned = cand.take(np.arange(4))
    turned.T = turned.T @ np.diag([-1.0, -1.0, 1.0, 1.0])
    y = encode(crops(one, turned, [[0, k] for k in range(4)]))
    cfg = CandidateConfig()
    surface = cfg.surface_points * 9  # the observed points (and their normals): the same points, turned
    t = half_turn(x, cfg)
    np.testing.assert_allclose(t[:, :surface], y[:, :surface], atol=1e-5)
    # the globals: the same up to the hand points' grid, which is not mirror-symmetric to the last point
    np.testing.assert_allclose(t[:, -10:], y[:, -10:], atol=0.05)


def test_a_candidate_rebuilt_from_its_record_is_bit_identical():
    """The scorer's inputs come back from a label record alone, the same bits every time and in
    any order of the grasps (each one's points are chosen by its own seeds)."""
    import json

    from sim.config import SimConfig
    from sim.labels6d import object_sets, read_shard, scene_candidates

    manifest = json.loads((SCORER_SMOKE / "manifest.json").read_text())
    cfg = SimConfig.from_dict(manifest["sim"])
    scene = read_shard(SCORER_SMOKE / "shard_00000.npz", manifest["object_names"])[2]  # a single object
    x1, y1 = scene_candidates(scene, cfg, object_sets())
    assert x1.shape[0] == len(scene["grasps"]) and x1.dtype == np.float32
    x3, y3 = scene_candidates(scene, cfg, object_sets())
    assert np.array_equal(x1, x3) and np.array_equal(y1, y3)
    # each grasp's slots depend on its own seeds only: the grasps in reverse order, each with its seeds, give
    # the same rows reversed
    from perception.grasp_candidates import ViewVolume, candidates_from_poses, crops, encode
    from sim.labels6d import posed_from_record, render_view

    obs = render_view(posed_from_record(scene, object_sets()), cfg, scene["view"], scene["noise_seed"])
    vol = ViewVolume([(obs.depth, obs.K, obs.T_world_camera)])
    n = len(scene["grasps"])
    cand = candidates_from_poses(vol, np.array([g["T_world_grasp"] for g in scene["grasps"]]),
                                 np.array([g["width"] for g in scene["grasps"]]))
    seeds = [[scene["seed"], k] for k in range(n)]
    backwards = encode(crops(vol, cand.take(np.arange(n)[::-1]), seeds[::-1]))
    assert np.array_equal(backwards[::-1], x1) and n > 1


def test_the_labels_per_rule_follow_the_records():
    from sim.gripper import EMPTY, PREGRASP_COLLISION, SUCCESS
    from sim.labels6d import SCORER_CAUSES, scorer_labels

    g = lambda **kw: {"success": False, "lifted": False, "contact": None, "cause": EMPTY, **kw}  # noqa: E731
    y = scorer_labels([g(success=True, lifted=True, cause=SUCCESS, contact=False),
                       g(success=True, lifted=True, cause=SUCCESS, contact=True),
                       g(cause=PREGRASP_COLLISION), g(success=True, lifted=True, cause=SUCCESS), g(contact=False)])
    assert y[:, 0].tolist() == [1, 1, 0, 1, 0]
    assert y[:, 1].tolist() == [1, 0, 0, -1, 0]  # the strict rule needs the contact on the approach recorded
    assert [SCORER_CAUSES[c] if c >= 0 else None for c in y[:, 2]] == \
        ["success", "contact on the approach", "pre-grasp collision", None, "nothing between the fingers"]
    # the strict world's records: its hand stops at a contact, so VGN's outcome is never seen
    strict = scorer_labels([g(success=True, lifted=True, cause=SUCCESS, contact=False)], vgn_rule=False)
    assert strict.tolist() == [[-1, 1, 0]]


def test_strict_world_labels_refuse_vgn_kinds_and_vgn_labels_refuse_ycb_ones(tmp_path):
    from graspkit.tasks.sim.settings import protocol_config
    from sim.labels6d import Labels6DConfig, generate

    with pytest.raises(GraspkitError, match="need other objects than protocol=strict's world"):
        generate(tmp_path / "a", range(1), protocol_config("strict"), Labels6DConfig(kinds=("packed", "ycb_single")),
                 progress=False)
    with pytest.raises(GraspkitError, match="protocol=strict"):
        generate(tmp_path / "b", range(1), protocol_config("vgn_checked"), Labels6DConfig(kinds=("ycb_single",)),
                 progress=False)
    with pytest.raises(GraspkitError, match="unknown labels6d scene kind"):
        Labels6DConfig.from_dict({"kinds": ["heap"]})


@pytest.fixture(scope="module")
def smoke_export(tmp_path_factory):
    """A scorer export from the smoke labels (one epoch): the bad-input tests' export."""
    from hydra.utils import instantiate

    from graspkit import registry
    from graspkit.model_factory import build_model
    from graspkit.training import fit_and_export, instantiate_datamodule
    from tests.helpers import compose_train

    tmp = tmp_path_factory.mktemp("scorer")
    spec = registry.get("grasp6d")
    cfg = compose_train(tmp / "run", "experiment=grasp6d_scorer", *spec.smoke, "data.root=[" + str(SCORER_SMOKE) + "]",
                        "data.cache_dir=" + str(ROOT / ".cache" / "grasp_scorer_tests"), "trainer.max_epochs=1",
                        "logger=none", "export.quantize=fp32")
    dm = instantiate_datamodule(cfg)
    dm.setup()
    runner = instantiate(cfg.task.runner)
    return fit_and_export(runner, build_model(cfg, dm), dm, tmp / "export", cfg).folder


def test_the_scorer_export_plans_and_refuses_bad_views_in_one_line(smoke_export, tmp_path):
    import graspkit

    pred = graspkit.load_export(smoke_export)
    result = pred.predict_input("depth", str(EXAMPLE), {})
    assert result["candidates"] > result["collision_free"] >= result["scored"] > 0
    scores = [g["score"] for g in result["grasps"]]
    assert scores == sorted(scores, reverse=True) and all(s >= result["threshold"] for s in scores)
    [png] = pred.save(result, tmp_path, "plan")
    assert png.stat().st_size > 0
    view = dict(np.load(EXAMPLE))
    with pytest.raises(GraspkitError, match="H x W"):
        pred.plan(view["depth"][None], view["K"], view["T_world_camera"])
    T = view["T_world_camera"].copy()
    T[0, 3] = np.nan
    with pytest.raises(GraspkitError, match="NaN"):
        pred.plan(view["depth"], view["K"], T)
    empty = np.full_like(view["depth"], 2.0)  # every reading beyond the workspace: an empty cloud
    with pytest.raises(GraspkitError, match="shows nothing"):
        pred.plan(empty, view["K"], view["T_world_camera"])
    np.savez(tmp_path / "nan_pose.npz", depth=view["depth"], K=view["K"], T_world_camera=T)
    with pytest.raises(GraspkitError, match="finite"):
        pred.predict_input("depth", str(tmp_path / "nan_pose.npz"), {})


def test_the_scorer_planner_runs_in_the_benchmark_with_its_overrides(smoke_export):
    from graspkit.tasks.sim.planners import load_planner
    from sim.protocol import SensorInput

    planner = load_planner(str(smoke_export))
    assert planner.name.startswith("grasp scorer (auto rule")
    planner.set_decode({"threshold": 0.0, "rule": "strict"})
    assert "strict rule, threshold 0" in planner.name
    view = dict(np.load(EXAMPLE))
    grasps = planner.plan(SensorInput(None, view["depth"], view["K"], view["T_world_camera"]), np.random.default_rng(0))
    assert grasps and [g.score for g in grasps] == sorted((g.score for g in grasps), reverse=True)
    with pytest.raises(GraspkitError, match="unknown setting"):
        planner.set_decode({"treshold": 0.5})
    with pytest.raises(GraspkitError, match="rule must be"):
        planner.set_decode({"rule": "lenient"})


@pytest.mark.slow
def test_the_scorer_server_answers_bad_views_with_4xx_and_survives(smoke_export):
    """graspkit serve on a scorer export: an empty cloud, a depth of the wrong shape, a NaN camera
    pose each get a 4xx with one line; the next good request is answered."""
    import io
    import json

    from graspkit.serve_client import LocalServer

    with np.load(EXAMPLE) as z:
        depth, K, T = z["depth"], z["K"], z["T_world_camera"]

    def npy(a) -> bytes:
        buf = io.BytesIO()
        np.save(buf, a)
        return buf.getvalue()

    camera = json.dumps({"K": K.tolist(), "T_world_camera": T.tolist()})
    nan_pose = json.dumps({"K": K.tolist(), "T_world_camera": np.where(np.eye(4) > 0, np.nan, T).tolist()})
    with LocalServer(smoke_export) as s:
        bad = [s.post_file("depth", "d.npy", npy(np.full_like(depth, 2.0)), {"camera": camera}),
               s.post_file("depth", "d.npy", npy(depth[None]), {"camera": camera}),
               s.post_file("depth", "d.npy", npy(depth), {"camera": nan_pose})]
        assert [b[0] for b in bad] == [422, 422, 422], bad
        assert all(len(str(b[1]).splitlines()) == 1 for b in bad)
        status, body = s.post_file("depth", "view.npz", EXAMPLE.read_bytes())
        assert status == 200 and body["result"]["scored"] > 0, body
    assert s.returncode == 0 and "Traceback" not in s.log
