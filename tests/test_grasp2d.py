"""The grasp2d task: rectangle geometry and the Cornell metric on hand-computed cases, the
Cornell reader, GG-CNN's training maps, a tiny train/export/predict run and bad inputs.
(The model contract, for every grasp2d model config, is tests/test_contract.py.)"""

import json

import cv2
import numpy as np
import pytest

from datamodules.cornell import GraspTrainingSet, load_cornell, read_pcd_depth, read_rectangles
from datamodules.preprocessing import grasp_frame
from evaluation.grasp2d import angle_difference, grasp_matches, image_hits, rect_iou
from evaluation.protocols import ImageKFold
from perception.errors import GraspkitError
from perception.grasp2d import (decode_grasps, grasp_to_rect, grasps_through, invert_affine, rect_to_grasp,
                                render_maps, transform_rects)
from graspkit.predict import main as predict_main
from tests.helpers import ROOT, assert_one_line_error, compose_train, run_cli, run_in_process

CORNELL = ROOT / "data" / "cornell"


def square(cx=0.0, cy=0.0, side=2.0, angle=0.0):
    return grasp_to_rect(cx, cy, angle, side, side)


# ----------------------------------------------------------------------------- geometry, metric
def test_rect_iou_hand_cases():
    a = square()
    assert rect_iou(a, a) == pytest.approx(1.0)
    # shifted by half a side: intersection 2, union 6
    assert rect_iou(a, square(cx=1.0)) == pytest.approx(1 / 3)
    # a square and itself turned 45 degrees: the octagon over the union is 1/sqrt(2)
    assert rect_iou(a, square(angle=np.pi / 4)) == pytest.approx(1 / np.sqrt(2), abs=1e-5)
    # contained: 2x2 inside 4x4
    assert rect_iou(a, square(side=4.0)) == pytest.approx(0.25)
    assert rect_iou(a, square(cx=5.0)) == 0.0
    # corner order (clockwise or not) does not matter
    assert rect_iou(a[::-1], square(cx=1.0)) == pytest.approx(1 / 3)


def test_angles_wrap_a_half_turn():
    assert np.degrees(angle_difference(np.radians(80), np.radians(-80))) == pytest.approx(20)
    assert angle_difference(0.1, 0.1 + np.pi) == pytest.approx(0, abs=1e-9)
    # corner 0 -> 1 along +x is 0 degrees; along -y (up in the image) is +90, wrapped to -90
    assert rect_to_grasp([[0, 0], [10, 0], [10, 4], [0, 4]])[2] == pytest.approx(0)
    assert np.degrees(rect_to_grasp([[0, 0], [0, -10], [4, -10], [4, 0]])[2]) == pytest.approx(-90)
    assert np.degrees(rect_to_grasp([[0, 0], [10, -10], [12, -8], [2, 2]])[2]) == pytest.approx(45)


def test_rectangle_round_trip_and_similarity_maps():
    g = (40.0, 30.0, np.radians(25), 20.0, 8.0)
    cx, cy, a, length, jaw = rect_to_grasp(grasp_to_rect(*g))
    assert (cx, cy, a, length, jaw) == pytest.approx(g)
    # a mirror image flips the angle's sign; a scale of 2 doubles the opening and the jaw
    mirror = np.array([[-1.0, 0, 100], [0, 1, 0]])
    assert rect_to_grasp(transform_rects(grasp_to_rect(*g), mirror)[0])[2] == pytest.approx(-g[2])
    moved = grasps_through(np.array([[*g, 0.9]]), np.array([[2.0, 0, 5], [0, 2.0, 7]]))[0]
    assert moved[:5] == pytest.approx([85, 67, g[2], 40, 16])
    assert moved[5] == 0.9


def test_rectangle_metric():
    truth = grasp_to_rect(50, 50, 0.0, 30, 10)[None]
    assert grasp_matches([50, 50, 0.0, 30, 15], truth)
    assert grasp_matches([50, 50, np.radians(29), 30, 15], truth)
    assert not grasp_matches([50, 50, np.radians(35), 30, 15], truth)  # angle beyond 30 degrees
    assert not grasp_matches([80, 50, 0.0, 30, 15], truth)  # no overlap
    assert grasp_matches([50, 50, np.radians(179 - 180), 30, 15], truth)  # -1 degree is 179
    # top-1 misses, the second of the top-5 matches
    grasps = np.array([[10, 10, 0, 30, 15, 0.9], [50, 50, 0, 30, 15, 0.8]])
    assert image_hits(grasps, truth, k=5) == (False, True)
    assert image_hits(grasps[::-1], truth, k=5) == (True, True)


# ----------------------------------------------------------------------------- data
def test_reader_skips_nan_rectangles_on_real_files(tmp_path):
    raw = (CORNELL / "01" / "pcd0165cpos.txt").read_text().splitlines()
    assert sum("nan" in line.lower() for line in raw) == 2
    rects = read_rectangles(CORNELL / "01" / "pcd0165cpos.txt")
    assert len(rects) == len(raw) // 4 - 1 and np.isfinite(rects).all()
    bad = tmp_path / "pcd0000cpos.txt"
    bad.write_text("1 2\n3 4\n5 6\n")
    with pytest.raises(GraspkitError, match="not a multiple of 4"):
        read_rectangles(bad)
    bad.write_text("1 2\n3 x\n5 6\n7 8\n")
    with pytest.raises(GraspkitError, match=":2: expected 'x y'"):
        read_rectangles(bad)


def test_reader_on_the_vendored_folder_and_the_full_layout(tmp_path):
    images = load_cornell(CORNELL)
    assert len(images) == 100 and sum(len(i.positive) for i in images) == 473  # the NaN one skipped
    assert images[0].name == "pcd0100" and images[0].rgb.shape == (240, 320, 3) and images[0].depth is None
    # the full layout: a folder with a point cloud gets a depth image
    folder = tmp_path / "02"
    folder.mkdir()
    rgb = np.full((12, 16, 3), 90, np.uint8)
    cv2.imwrite(str(folder / "pcd0200r.png"), rgb)
    (folder / "pcd0200cpos.txt").write_text("2 2\n8 2\n8 5\n2 5\n")
    (folder / "pcd0200.txt").write_text("# .PCD v.7\nFIELDS x y z rgb index\nSIZE 4 4 4 4 4\nTYPE F F F F U\n"
                                        "COUNT 1 1 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n"
                                        "1.0 2.0 650.0 0 17\n1.0 2.0 700.0 0 191\n")
    [one] = load_cornell(tmp_path, folders=[2])
    assert one.depth.shape == (12, 16) and np.isfinite(one.depth).sum() == 2
    assert one.depth[1, 1] == pytest.approx(0.65) and one.depth[11, 15] == pytest.approx(0.70)
    with pytest.raises(GraspkitError, match="not a Cornell point cloud"):
        (folder / "pcd0200.txt").write_text("garbage\n")
        read_pcd_depth(folder / "pcd0200.txt", (12, 16))
    with pytest.raises(GraspkitError, match="holds no Cornell folder"):
        load_cornell(ROOT / "conf")


def test_rendered_maps_decode_back_to_matching_grasps():
    """GG-CNN's ground-truth maps, decoded as a prediction is, give grasps that the rectangle
    metric accepts on every real image (the maps, frames and decoder agree)."""
    for image in load_cornell(CORNELL, max_images=25):
        M = grasp_frame(image.rgb.shape, 240, 176)
        maps = render_maps(transform_rects(image.positive, M), (176, 176), 88.0)
        assert maps[0].sum() > 0 and set(np.unique(maps[0])) <= {0.0, 1.0}
        grasps = grasps_through(decode_grasps(maps, k=5, sigma=1.0, min_distance=10, threshold=0.1, width_norm=88.0),
                                invert_affine(M))
        assert image_hits(grasps, image.positive) == (True, True), image.name


def test_augmented_samples_move_image_and_maps_together():
    [image] = load_cornell(CORNELL, max_images=1)
    plain = GraspTrainingSet([image.rgb], [image.positive], 240, 176, 88.0, 0.0, (1.0, 1.0), 0.0, False)
    x, maps = plain[0]
    M = grasp_frame(image.rgb.shape, 240, 176)
    assert np.array_equal(maps.numpy(), render_maps(transform_rects(image.positive, M), (176, 176), 88.0))
    import torch

    torch.manual_seed(3)
    turned = GraspTrainingSet([image.rgb], [image.positive], 240, 176, 88.0, 180.0, (0.9, 1.1), 0.1, True)
    x2, maps2 = (t.numpy() for t in turned[0])
    # the object (darker than the white background) stays under its grasp regions
    on = maps2[0] > 0
    assert on.any() and x2[:, on].mean() < x2.mean() - 0.05
    assert maps2[0].sum() == pytest.approx(float(maps[0].sum()), rel=0.35)


def test_image_kfold_tests_each_image_once():
    folds = list(ImageKFold(5, seed=0).splits(np.zeros(23)))
    tested = np.concatenate([f.test for f in folds])
    assert len(folds) == 5 and sorted(tested) == list(range(23))
    assert all(len(set(f.train) & set(f.test)) == 0 for f in folds)
    with pytest.raises(ValueError, match="object-wise"):
        list(ImageKFold(5, by_group=True).splits(np.zeros(10), groups=np.zeros(10)))


# ----------------------------------------------------------------------------- a tiny run
@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    from graspkit import registry
    from graspkit.training import train

    out = tmp_path_factory.mktemp("grasp2d")
    train(compose_train(out, "task=grasp2d", "model=ggcnn2", *registry.get("grasp2d").smoke, "trainer.max_epochs=2",
                        "logger=none"))
    return out


def test_tiny_run_writes_metrics_tables_and_overlays(tiny_run):
    metrics = json.loads((tiny_run / "metrics.json").read_text())
    assert metrics["eval/folds"] == 3 and metrics["eval/images"] == 12
    for key in ("eval/acc_top1_mean", "eval/acc_top5_mean", "eval/fold2_top1"):
        assert 0.0 <= metrics[key] <= 1.0
    assert metrics["eval/acc_top5_mean"] >= metrics["eval/acc_top1_mean"]
    rows = (tiny_run / "per_image.csv").read_text().splitlines()
    assert len(rows) == 13 and rows[0].startswith("image,fold,top1_hit")
    assert "| fold | test images |" in (tiny_run / "tables.md").read_text()
    assert len(list((tiny_run / "overlays").glob("*.png"))) >= 2
    meta = json.loads((tiny_run / "export" / "model.json").read_text())
    assert meta["task"] == "grasp2d" and meta["crop"] == 64 and meta["decode"]["k"] == 5
    # the predicted jaw is the training rectangles' median jaw / opening (the export: all 12 images)
    g = np.array([rect_to_grasp(r) for i in load_cornell(CORNELL, max_images=12) for r in i.positive])
    assert meta["decode"]["jaw_ratio"] == pytest.approx(np.median(g[:, 4] / g[:, 3]))
    assert 0.4 < metrics["eval/jaw_ratio"] < 1.2


def test_a_collapsed_quality_map_is_caught():
    from graspkit.tasks.grasp2d.runner import collapsed

    samples = load_cornell(CORNELL, max_images=12)
    training = GraspTrainingSet([s.rgb for s in samples], [s.positive for s in samples], 96, 64, 32.0, 0.0,
                                (1.0, 1.0), 0.0, False)
    quality = np.stack([training[i][1][0].numpy() for i in range(len(training))])
    assert collapsed(quality) is None  # the real targets peak where each object lies
    spiked = quality.copy()
    spiked[:8, 0, 0] = 2.0  # 8 of 12 maps peak at the corner, as GG-CNN2's collapsed fit did
    assert collapsed(spiked) == "8 of 12 quality maps peak at pixel (0, 0)"
    assert collapsed(spiked[:5]) is not None and collapsed(spiked[4:]) is None  # 4 of 8 is not more than half


def test_a_final_fit_that_stays_collapsed_is_an_error_and_writes_nothing(tmp_path):
    """collapse_share=0 calls every fit collapsed: three seeds, then a one-line error, no export."""
    from graspkit import registry
    from graspkit.training import FINAL_ATTEMPTS, train

    cfg = compose_train(tmp_path / "run", "task=grasp2d", "model=ggcnn2", *registry.get("grasp2d").smoke,
                        "task.protocol.n_splits=2", "trainer.max_epochs=1", "logger=none",
                        "task.runner.collapse_share=0.0")
    with pytest.raises(GraspkitError, match=f"stayed degenerate over {FINAL_ATTEMPTS} seeds: .* quality maps peak at pixel"):
        train(cfg)
    assert not (tmp_path / "run" / "export").exists() and not (tmp_path / "run" / "export.partial").exists()
    ckpts = tmp_path / "run" / "checkpoints"
    assert ckpts.is_dir() and not list(ckpts.glob("*.ckpt"))  # the rejected fits' checkpoints are gone


def test_jaw_rule_fixed_or_from_training_rectangles():
    from graspkit.tasks.grasp2d.runner import Grasp2DTask

    rects = [np.array([grasp_to_rect(0, 0, 0, 20, 10), grasp_to_rect(0, 0, 1, 10, 10)]),
             np.array([grasp_to_rect(5, 5, 0, 10, 8)])]
    assert Grasp2DTask().jaw_ratio_of(rects) == pytest.approx(0.8)  # the median of 0.5, 1.0, 0.8
    assert Grasp2DTask(jaw_ratio=0.5).jaw_ratio_of(rects) == 0.5


@pytest.mark.slow
def test_predict_cli_grasps_pose_and_overlay(tiny_run, tmp_path):
    image = CORNELL / "01" / "pcd0101r.png"
    proc = run_cli("predict.py", tiny_run / "export", "--image", image, "--json", "--top-k", "3", "--out", tmp_path)
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout)
    assert 1 <= len(result["grasps"]) <= 3
    g = result["grasps"][0]
    assert 0 <= g["x"] < 320 and 0 <= g["y"] < 240 and -90 <= g["angle_deg"] < 90 and g["width_px"] > 0
    assert (tmp_path / "pcd0101r_grasps.png").is_file()
    # with a depth image and a camera: robot-frame poses
    depth = np.full((240, 320), 0.6, np.float32)
    np.save(tmp_path / "depth.npy", depth)
    camera = tmp_path / "camera.json"
    camera.write_text(json.dumps({"K": [[290, 0, 160], [0, 290, 120], [0, 0, 1]],
                                  "T_base_camera": [[1, 0, 0, 0.5], [0, -1, 0, 0], [0, 0, -1, 0.8], [0, 0, 0, 1]]}))
    proc = run_in_process(predict_main, tiny_run / "export", "--image", image, "--depth", tmp_path / "depth.npy",
                          "--camera", camera, "--json")
    assert proc.returncode == 0, proc.stderr
    pose = json.loads(proc.stdout)["grasps"][0]["robot_grasp"]
    assert pose["depth_m"] == pytest.approx(0.6) and pose["position_m"][2] == pytest.approx(0.2, abs=1e-6)


@pytest.mark.slow
def test_predict_bad_inputs_are_one_line_errors(tiny_run, tmp_path):
    export = tiny_run / "export"
    image = CORNELL / "01" / "pcd0101r.png"
    broken = tmp_path / "broken.png"
    broken.write_bytes(image.read_bytes()[:200])
    np.save(tmp_path / "small.npy", np.ones((10, 10), np.float32))
    np.save(tmp_path / "ok.npy", np.full((240, 320), 0.6, np.float32))
    np.save(tmp_path / "nan.npy", np.full((240, 320), np.nan, np.float32))
    camera = tmp_path / "camera.json"
    camera.write_text(json.dumps({"K": [[290, 0, 160], [0, 290, 120], [0, 0, 1]]}))
    cases = [
        (["--image", tmp_path / "missing.png"], "image not found"),
        (["--image", broken], "not a readable image"),
        (["--image", image, "--depth", tmp_path / "small.npy", "--camera", camera], "depth is (10, 10)"),
        (["--image", image, "--depth", tmp_path / "nan.npy", "--camera", camera], "no valid reading"),
        (["--image", image, "--depth", tmp_path / "ok.npy"], "takes RGB only"),
        (["--image", image, "--top-k", "0"], "--top-k must be at least 1"),
        (["--text", "a mug"], "--text needs a 'text' export"),
    ]
    for i, (args, message) in enumerate(cases):  # one as a real process, the rest in this one
        proc = run_cli("predict.py", export, *args) if i == 0 else run_in_process(predict_main, export, *args)
        assert_one_line_error(proc)
        assert message in proc.stderr, (args, proc.stderr)


@pytest.mark.slow
def test_model_server_grasp2d(tiny_run, tmp_path):
    """graspkit serve on a grasp2d export: an image with depth, camera and top_k; bad options as 4xx."""
    import io

    from graspkit.serve_client import LocalServer

    png = (CORNELL / "01" / "pcd0101r.png").read_bytes()
    buf = io.BytesIO()
    np.save(buf, np.full((240, 320), 0.6, np.float32))
    camera = json.dumps({"K": [[290, 0, 160], [0, 290, 120], [0, 0, 1]]})
    with LocalServer(tiny_run / "export") as s:
        status, body = s.post_file("image", "rgb.png", png, {"camera": camera, "top_k": "2"},
                                   files={"depth": ("depth.npy", buf.getvalue())})
        assert status == 200, body
        grasps = body["result"]["grasps"]
        assert 1 <= len(grasps) <= 2 and grasps[0]["robot_grasp"]["depth_m"] == pytest.approx(0.6)
        bad = [s.post_file("image", "rgb.png", png, {"top_k": "many"}),
               s.post_file("image", "rgb.png", png, files={"depth": ("depth.txt", b"1 2 3")}),
               s.post_file("image", "rgb.png", png, files={"depth": ("depth.npy", b"not numpy")}),
               s.post_json({"text": "a mug"})]
        assert [b[0] for b in bad] == [400, 415, 422, 400], bad
    assert s.returncode == 0 and "Traceback" not in s.log


def test_first_fold_script_runs_one_split(capsys):
    from graspkit import registry
    from scripts.first_fold import main

    main(["task=grasp2d", "model=ggcnn2", *registry.get("grasp2d").smoke, "trainer.max_epochs=1"])
    line = capsys.readouterr().out.strip().splitlines()[-1]
    assert "eval/acc_top1_mean" in line and "on the first split" in line


def test_grasp2d_export_plans_in_the_simulator_and_reports_puma560_joints(tiny_run, sim_boxes):
    """The physics benchmark's adapter: the net's best pixels, through the depth and K, become
    top-down grasps at the top under the fingers, those whose hand clears the cloud first; with
    `arm: puma560` in the camera, predict adds the arm's joints."""
    from graspkit.tasks.grasp2d.predictor import Grasp2DPredictor
    from graspkit.tasks.sim.planners import Grasp2DPlanner, TopDown, valid_points
    from perception.grasp_pose import CameraConfig
    from tests.helpers import sim_box_sensor

    sensor, _ = sim_box_sensor(sim_boxes[1])
    top_down = TopDown(workspace=10.0)
    grasps = Grasp2DPlanner(tiny_run / "export", top_down).plan(sensor, np.random.default_rng(0))
    assert 1 <= len(grasps) <= 10
    cloud = valid_points(sensor)
    # grasps whose hand clears the cloud first, each part best first
    clear = [top_down.clear(g, cloud) for g in grasps]
    assert clear == sorted(clear, reverse=True)
    for part in (True, False):
        scores = [g.score for g, c in zip(grasps, clear) if c == part]
        assert scores == sorted(scores, reverse=True)
    for g in grasps:
        T = g.T_world_grasp
        assert T[:3, 2] == pytest.approx([0, 0, -1]) and abs(T[2, 0]) < 1e-9
        # grasp_depth below the highest point under the open fingers, or where the fingertips clear the table
        top = top_down.top_under_fingers(cloud, T[:3, 3], T[:3, 0], np.nan)
        assert T[2, 3] == pytest.approx(max(top - top_down.grasp_depth, 0.03), abs=1e-6)
    camera = CameraConfig(sensor.K, sensor.T_world_camera, arm="puma560")
    result = Grasp2DPredictor(tiny_run / "export").predict(sensor.rgb, sensor.depth, camera, top_k=1)
    arm = result["grasps"][0]["robot_grasp"]["puma560"]
    assert set(arm) == {"reachable", "joints_deg", "configuration"}
    assert "PUMA560" in Grasp2DPredictor.describe(result)


def test_init_from_a_run_starts_from_its_weights_and_refuses_other_nets(tiny_run, tmp_path):
    """Sim pre-training then fine-tuning: model.module.init_from=RUN loads the run's final fit
    (checkpoints/last.ckpt); another input-channel count or architecture is a one-line error."""
    import torch

    from models.grasp_maps import GraspMapModule

    ckpt = torch.load(tiny_run / "checkpoints" / "last.ckpt", map_location="cpu", weights_only=True)
    hp = {k: ckpt["hyper_parameters"][k] for k in ("arch", "in_channels", "filters")}
    module = GraspMapModule(**hp, init_from=str(tiny_run))
    for k, v in module.net.state_dict().items():
        assert torch.equal(v, ckpt["state_dict"][f"net.{k}"]), k
    first = next(k for k in module.net.state_dict() if k.endswith("weight"))
    assert not torch.equal(GraspMapModule(**hp).net.state_dict()[first], module.net.state_dict()[first])  # a fresh net differs
    with pytest.raises(GraspkitError, match="input channels"):
        GraspMapModule(**{**hp, "in_channels": hp["in_channels"] + 1}, init_from=str(tiny_run))
    with pytest.raises(GraspkitError, match="another architecture"):
        GraspMapModule(arch="grconvnet", in_channels=hp["in_channels"], channels=8, init_from=str(tiny_run))
    with pytest.raises(GraspkitError, match="no checkpoint"):
        GraspMapModule(**hp, init_from=str(tmp_path))
    (tmp_path / "bad.ckpt").write_bytes(b"not a checkpoint")
    with pytest.raises(GraspkitError, match="cannot read"):
        GraspMapModule(**hp, init_from=str(tmp_path / "bad.ckpt"))
