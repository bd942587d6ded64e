"""The scene task through train.py's real configs (tiny limits), its exports, and predict.py
on real images and captures, including bad inputs."""

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from graspkit.training import train
from graspkit.predict import main as predict_main
from tests.helpers import ROOT, assert_one_line_error, compose_train, one_line_error_in_process, run_cli, run_in_process

TINY = ["task=scene", "task.protocol.n_repeats=1"]
# the learned segmenter at its smallest: 3 renders, one epoch of a 4-wide U-Net
L = "task.runner.segmentation.learned"
TINY_LEARNED = [f"{L}.data.scenes=3", f"{L}.data.val_scenes=1", f"{L}.data.crop=[64,64]", f"{L}.module.base=4",
                f"{L}.max_epochs=1", f"{L}.progress=false", f"{L}.data.n_jobs=1"]  # n_jobs=1: no worker processes to start
TRASH = ROOT / "data" / "trashnet_subset"
MUG = ROOT / "data" / "rgbd_tabletop" / "red_mug.npz"


def compose_scene(tmp_path, *overrides):
    return compose_train(tmp_path, *TINY, *overrides)


@pytest.fixture(scope="module")
def bovw_run(tmp_path_factory):
    """experiment=scene_clutter, tiny: BoVW on TrashNet glass/metal, TrashNet plastic as the
    unknown class, two rendered clutter scenes and every real table capture."""
    out = tmp_path_factory.mktemp("bovw")
    value = train(compose_scene(out, "experiment=scene_clutter", "model=bovw_svm", "data=trashnet",
                                "data.classes=[glass,metal]", "data.max_side=128",
                                "model.estimator.vocabulary_size=64", "model.estimator.max_side=96",
                                f"task.runner.open_set.unknown={TRASH}", "task.runner.open_set.unknown_classes=[plastic]",
                                "task.runner.clutter.scenes=2", "task.runner.clutter.heldout_scenes=2",
                                "task.runner.clutter.overlays=1", *TINY_LEARNED,
                                f"{L}.cache_dir={out / 'segmenter'}", f"{L}.data.cache_dir={out / 'renders'}"))
    return out, value


@pytest.fixture(scope="module")
def cnn_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("crop_cnn")
    value = train(compose_scene(out, "model=crop_cnn_scratch", "data=trashnet", "data.max_side=128", "trainer.max_epochs=2",
                                "evaluate_variants=[int8,no_tta]"))
    return out, value


def test_scene_defaults_compose():
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=["task=scene", "model=bovw_svm"])
    assert cfg.data.name == "caltech_objects" and cfg.task.protocol.train_fraction == 0.7
    assert cfg.optimized_metric == "eval/acc_mean"
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=["task=scene", "model=crop_cnn", "data=trashnet"])
    assert cfg.trainer.max_epochs == cfg.model.max_epochs and cfg.data.name == "trashnet"


@pytest.mark.slow  # the tiny scene_clutter run (about 30 s): not in the inner loop
def test_bovw_run_outputs(bovw_run):
    out, value = bovw_run
    metrics = json.loads((out / "metrics.json").read_text())
    assert value == metrics["eval/acc_mean"] and metrics["eval/acc_mean"] > 0.45
    assert metrics["eval/test_images_per_repeat"] == 72  # 2 classes x (120 - 84)
    assert (out / "confusion_matrix.png").stat().st_size > 1000
    meta = json.loads((out / "export" / "model.json").read_text())
    assert meta["task"] == "scene" and meta["format"] == "skops" and meta["segmentation"]["variant"] == "auto"


@pytest.mark.slow  # the tiny scene_clutter run (about 30 s): not in the inner loop
def test_clutter_experiment_outputs(bovw_run):
    """The clutter table, per-scene scores, the open-set figures and the export's calibrated
    rejection threshold; every real table capture holds exactly one object."""
    out, _ = bovw_run
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["eval/clutter/depth/calibrated/scenes"] == 2 and len(metrics["clutter/per_scene"]) == 4
    assert metrics["eval/clutter/depth/calibrated/overlap_f"] > 0.6 and metrics["eval/clutter/depth/calibrated/spurious"] <= 2
    assert metrics["eval/clutter/depth/tabletop/captures"] == 10 and metrics["eval/clutter/depth/tabletop/one_object"] == 1.0
    for kind in ("robot_kept", "off_table_kept", "splits", "merges", "missed_flat"):
        assert metrics[f"eval/clutter/depth/heldout/{kind}"] >= 0
    for key in ("acc", "balanced_acc", "known_accepted", "unknown_rejected", "auroc"):
        assert 0 <= metrics[f"eval/open_set_{key}"] <= 1
    # the threshold accepts 0.95 of one half of the held-out known crops; on the other half (36 crops
    # of a 64-word BoVW) it lands near that
    assert 0.5 <= metrics["eval/open_set_known_accepted"] <= 1
    # the held-out renders: randomized sensors and distractors, scored beside the calibrated ones
    # every segmenter on the held-out renders (randomized sensors and distractors) beside the calibrated ones
    assert metrics["eval/clutter_segmenters"] == ["depth", "learned"]
    assert metrics["eval/clutter/learned/heldout/scenes"] == 2 and len(metrics["clutter/heldout_per_scene"]) == 4
    assert 0 <= metrics["eval/clutter/depth/heldout/overlap_f"] <= 1
    table = (out / "clutter.md").read_text()
    row = (f"| rules (depth) | held-out sensors and distractors | {metrics['eval/clutter/depth/heldout/overlap_f']:.3f} "
           f"| {metrics['eval/clutter/depth/heldout/iou75']:.3f} |")
    assert row in table and "| learned (U-Net) | calibrated renders |" in table
    assert "| rules (depth) | rgbd_tabletop: one object found | 10 of 10 |" in table
    assert (out / "clutter_overlays.png").stat().st_size > 5000 and (out / "tabletop_overlays.png").stat().st_size > 5000
    assert (out / "clutter_heldout_overlays.png").is_file() and (out / "clutter_heldout_learned_overlays.png").is_file()
    assert (out / "tabletop_overlays_learned.png").is_file()
    meta = json.loads((out / "export" / "model.json").read_text())
    assert meta["reject"]["threshold"] == pytest.approx(metrics["eval/reject_threshold"])
    assert meta["segmentation"]["depth"]["split"] == "watershed" and meta["gripper"]["finger_px"] == 10
    # the export carries the learned segmenter (ONNX, its card, its checkpoint)
    assert meta["segmentation"]["learned"]["path"] == "segmenter" and "trainer" not in meta["segmentation"]["learned"]
    card = json.loads((out / "export" / "segmenter" / "segmenter.json").read_text())
    from perception.clutter import mesh_split

    split = mesh_split([p.stem for p in (ROOT / "data" / "ycb_meshes").glob("*.ply")])
    assert card["data"]["scenes"] == 3 and card["data"]["meshes"] == split["train"]
    assert "active_stereo" not in card["data"]["randomize"]["sensors"] and "franka" not in card["data"]["randomize"]["distractors"]


@pytest.mark.slow  # the tiny scene_clutter run (about 30 s): not in the inner loop
def test_low_confidence_objects_are_unknown(bovw_run):
    """Above the calibrated threshold the class, below it 'unknown' with the closest class;
    geometry and grasp stay either way."""
    from graspkit.tasks.scene.predictor import ScenePredictor
    from perception.image_io import read_rgbd

    out, _ = bovw_run
    from perception.grasp_pose import CameraConfig

    c = read_rgbd(MUG)
    camera = CameraConfig.from_dict({"K": c["K"]})
    predictor = ScenePredictor(out / "export")
    predictor.reject = {"threshold": 0.0}
    (known,) = predictor.predict(c["rgb"], c["depth"], camera)
    predictor.reject = {"threshold": 1.01}
    (unknown,) = predictor.predict(c["rgb"], c["depth"], camera)
    assert known["label"] in ("glass", "metal") and "closest_class" not in known
    assert unknown["label"] == "unknown" and unknown["closest_class"] == known["label"]
    assert unknown["grasp"] == known["grasp"] and unknown["area"] == known["area"]


@pytest.mark.slow  # the crop CNN run (about 25 s): not in the inner loop
def test_cnn_run_exports_onnx(cnn_run):
    out, value = cnn_run
    assert 0 <= value <= 1
    meta = json.loads((out / "export" / "model.json").read_text())
    assert meta["format"] == "onnx" and meta["image_size"] == 64 and meta["keep_aspect"] is True
    assert (out / "checkpoints" / "last.ckpt").is_file()
    import torch

    ckpt = torch.load(out / "checkpoints" / "last.ckpt", weights_only=True, map_location="cpu")
    assert "state_dict" in ckpt


@pytest.mark.slow  # the crop CNN run (about 25 s): not in the inner loop
def test_cnn_run_scores_its_splits_as_int8_and_without_tta(cnn_run):
    """evaluate_variants: the same fitted splits predict again through their INT8 models and
    without the flip TTA; each variant's figures sit beside the fp32 ones."""
    out, value = cnn_run
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["eval/acc_mean"] == pytest.approx(value)
    for variant in ("int8", "no_tta"):
        assert 0 <= metrics[f"{variant}/eval/acc_mean"] <= 1 and (out / variant).is_dir()
    state = out / "protocol_state"
    with np.load(state / "cv" / "split_000.npz") as a, np.load(state / "cv.int8" / "split_000.npz") as b, \
            np.load(state / "cv.no_tta" / "split_000.npz") as c:
        assert np.array_equal(a["test"], b["test"]) and np.array_equal(a["test"], c["test"])
        assert np.abs(a["proba"] - b["proba"]).mean() < 0.05  # INT8: close to fp32, not equal
        assert not np.allclose(a["proba"], b["proba"], atol=1e-6)
        assert not np.allclose(a["proba"], c["proba"], atol=1e-6)  # the flip changes the scores


def test_variants_are_checked_before_any_training():
    from graspkit.errors import GraspkitError
    from graspkit.model_factory import build_model

    for overrides, message in ((["model=bovw_svm", "evaluate_variants=[int8]"], "scikit-learn model"),
                               (["model=crop_cnn_scratch", "evaluate_variants=[int4]"], "unknown \\['int4'\\]")):
        cfg = compose_train(ROOT / "logs" / "unused", *TINY, *overrides)
        with pytest.raises(GraspkitError, match=message):
            build_model(cfg, None, state_dir=ROOT / "logs" / "unused")
    from graspkit.export import quantize_mode

    assert quantize_mode(compose_train(ROOT / "logs" / "unused", *TINY, "export.quantize=int8")) == "int8"
    assert quantize_mode(compose_train(ROOT / "logs" / "unused", *TINY, "export=false")) is None
    assert quantize_mode(compose_train(ROOT / "logs" / "unused", *TINY)) is None
    with pytest.raises(GraspkitError, match="export.quantize must be null, fp32 or int8, not 'int4'"):
        quantize_mode(compose_train(ROOT / "logs" / "unused", *TINY, "export.quantize=int4"))


@pytest.mark.slow  # the crop CNN run (about 25 s): not in the inner loop
def test_exported_cnn_sees_crops_as_training_did(cnn_run):
    """No train/serve skew: predict.py's ONNX path (letterboxed like training, from model.json)
    gives the checkpoint's own probabilities on a real, non-square image."""
    import torch

    from datamodules.scene import images_to_tensor
    from graspkit.tasks.scene.predictor import ScenePredictor
    from models.crop_cnn import CropCNNModule
    from perception.image_io import read_rgb

    out, _ = cnn_run
    image = read_rgb(TRASH / "metal" / "metal1.jpg")
    assert image.shape[0] != image.shape[1]
    ckpt = torch.load(out / "checkpoints" / "last.ckpt", weights_only=True, map_location="cpu")
    module = CropCNNModule(**ckpt["hyper_parameters"])
    module.load_state_dict(ckpt["state_dict"])
    with torch.no_grad():
        eager = module.inference_module()(images_to_tensor([image], 64, keep_aspect=True)).numpy()
    served = ScenePredictor(out / "export").classify([image])
    assert served.shape == (1, 3) and np.abs(served - eager).max() < 1e-5


@pytest.mark.slow
@pytest.mark.parametrize("run", ["bovw_run", "cnn_run"])
def test_predict_on_a_real_trashnet_image(request, tmp_path, run):
    out, _ = request.getfixturevalue(run)
    args = (out / "export", "--image", TRASH / "glass" / "glass1.jpg", "--out", tmp_path, "--json")
    # the BoVW export as a real process, the CNN's through the same code in this one
    proc = run_cli("predict.py", *args) if run == "bovw_run" else run_in_process(predict_main, *args)
    assert proc.returncode == 0, proc.stderr
    objects = json.loads(proc.stdout)
    assert len(objects) >= 1
    o = objects[0]
    assert o["label"] in ("glass", "metal", "plastic") and 0 <= o["score"] <= 1
    assert set(o["grasp"]) == {"x", "y", "theta_deg", "width_px", "collision", "collides_with"} and o["area"] > 1000
    assert (tmp_path / "glass1_objects.png").stat().st_size > 1000


@pytest.mark.slow
def test_predict_on_an_rgbd_capture_gives_a_robot_pose(bovw_run, tmp_path):
    out, _ = bovw_run
    camera = tmp_path / "camera.json"
    T = np.eye(4)
    T[:3, 3] = [0.5, 0.0, 0.8]
    camera.write_text(json.dumps({"T_base_camera": T.tolist()}))
    proc = run_in_process(predict_main, out / "export", "--image", MUG, "--camera", camera, "--json")
    assert proc.returncode == 0, proc.stderr
    objects = json.loads(proc.stdout)
    assert len(objects) == 1
    pose = objects[0]["robot_grasp"]
    assert 0.8 + 0.35 < pose["position_m"][2] < 0.8 + 0.9  # camera z shifted by the transform
    assert 0.05 < pose["width_m"] < 0.2


@pytest.mark.slow
def test_an_image_without_objects_gives_an_empty_list(bovw_run, tmp_path):
    out, _ = bovw_run
    blank = tmp_path / "blank.png"
    cv2.imwrite(str(blank), np.full((240, 320, 3), 200, np.uint8))
    proc = run_in_process(predict_main, out / "export", "--image", blank, "--json")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout) == []


def _bad_images(tmp_path):
    corrupt = tmp_path / "corrupt.jpg"
    corrupt.write_bytes(b"\xff\xd8\xff\xe0 definitely not a jpeg")
    empty = tmp_path / "empty.png"
    empty.write_bytes(b"")
    tiny = tmp_path / "tiny.png"
    cv2.imwrite(str(tiny), np.zeros((1, 1, 3), np.uint8))
    deep = tmp_path / "deep.png"
    cv2.imwrite(str(deep), np.full((64, 64, 3), 40000, np.uint16))
    alpha = tmp_path / "alpha.png"
    cv2.imwrite(str(alpha), np.full((64, 64, 4), 128, np.uint8))
    gray = tmp_path / "gray.png"
    cv2.imwrite(str(gray), np.full((64, 64), 128, np.uint8))
    wrong_keys = tmp_path / "wrong.npz"
    np.savez(wrong_keys, image=np.zeros((4, 4)))
    nan_depth = tmp_path / "nan.npz"
    np.savez(nan_depth, rgb=np.zeros((48, 64, 3), np.uint8), depth=np.full((48, 64), np.nan, np.float32), K=np.eye(3))
    return {"missing": tmp_path / "nope.jpg", "corrupt": corrupt, "empty": empty, "1x1": tiny, "16-bit": deep,
            "alpha": alpha, "grayscale": gray, "npz wrong keys": wrong_keys, "all-NaN depth": nan_depth}


@pytest.mark.slow
def test_bad_images_give_one_line_errors(bovw_run, tmp_path):
    out, _ = bovw_run
    from graspkit.predict import main

    for i, (name, path) in enumerate(_bad_images(tmp_path).items()):
        args = (out / "export", "--image", path, "--out", tmp_path / "pics", "--json")
        if i == 0:  # one as a real process, the rest through the same code in this one
            assert_one_line_error(run_cli("predict.py", *args))
        else:
            one_line_error_in_process(main, *args)
        assert not (tmp_path / "pics").exists() or not any((tmp_path / "pics").iterdir()), name


@pytest.mark.slow
def test_wrong_task_inputs_are_refused(bovw_run):
    out, _ = bovw_run
    assert "scene" in one_line_error_in_process(predict_main, out / "export", "--text", "a cup")


@pytest.mark.slow
def test_wrong_task_model_pair_is_a_config_error(tmp_path):
    line = one_line_error_in_process(lambda argv: train(compose_train(tmp_path, "task=scene", "model=text_svm")))
    assert "belongs to task 'text'" in line


@pytest.mark.slow  # the tiny scene_clutter run (about 30 s): not in the inner loop
def test_workspace_box_from_the_camera_keeps_objects_inside_it(bovw_run):
    from graspkit.tasks.scene.predictor import ScenePredictor
    from perception.grasp_pose import CameraConfig
    from perception.image_io import read_rgbd

    out, _ = bovw_run
    c = read_rgbd(MUG)
    predictor = ScenePredictor(out / "export")
    inside = CameraConfig.from_dict({"K": c["K"], "workspace_box": [[-1, -1, 0.1], [1, 1, 2.0]]})
    beyond = CameraConfig.from_dict({"K": c["K"], "workspace_box": [[-1, -1, 2.0], [1, 1, 3.0]]})
    assert len(predictor.predict(c["rgb"], c["depth"], inside)) == 1
    assert predictor.predict(c["rgb"], c["depth"], beyond) == []
    with pytest.raises(Exception, match="workspace_box must be"):
        CameraConfig.from_dict({"K": c["K"], "workspace_box": [[1, 1, 1], [0, 0, 0]]})


@pytest.mark.slow
def test_predict_lists_every_object_of_a_cluttered_table(bovw_run, tmp_path):
    """A rendered cluttered table through predict.py: every object with its grasp and collision
    flag (ids of real neighbours), and the overlay."""
    from perception.clutter import load_meshes, render_clutter

    out, _ = bovw_run
    meshes = load_meshes(sorted((ROOT / "data" / "ycb_meshes").glob("0[0-2]*.ply")))
    scene = render_clutter(meshes, seed=3)
    capture = tmp_path / "table.npz"
    np.savez(capture, rgb=scene.rgb, depth=scene.depth, K=scene.K)
    proc = run_in_process(predict_main, out / "export", "--image", capture, "--out", tmp_path, "--json")
    assert proc.returncode == 0, proc.stderr
    objects = json.loads(proc.stdout)
    ids = {o["id"] for o in objects}
    assert len(objects) >= max(2, len(scene.objects) - 2)
    for o in objects:
        assert isinstance(o["grasp"]["collision"], bool) and set(o["grasp"]["collides_with"]) <= ids - {o["id"]}
    assert (tmp_path / "table_objects.png").stat().st_size > 5000


@pytest.mark.slow
def test_model_server_scene(bovw_run, tmp_path):
    """graspkit serve on a scene export: an RGB-D capture (with a camera), a photo, and bad
    uploads (a truncated PNG, a text input, a wrong file type) as 4xx; the server stays up."""
    from graspkit.serve_client import LocalServer as Server

    out, _ = bovw_run
    photo = cv2.imencode(".png", cv2.imread(str(TRASH / "glass" / "glass1.jpg")))[1].tobytes()
    T = np.eye(4)
    T[:3, 3] = [0.5, 0.0, 0.8]
    with Server(out / "export") as s:
        status, body = s.post_file("image", "red_mug.npz", MUG.read_bytes(), {"camera": json.dumps({"T_base_camera": T.tolist()})})
        assert status == 200 and len(body["result"]) == 1
        assert 0.8 + 0.35 < body["result"][0]["robot_grasp"]["position_m"][2] < 0.8 + 0.9
        status, body = s.post_file("image", "glass1.png", photo)
        assert status == 200 and body["result"] and body["result"][0]["label"] in ("glass", "metal", "unknown")
        bad = [s.post_file("image", "cut.png", photo[: len(photo) // 3]), s.post_json({"text": "a cup"}),
               s.post_file("image", "notes.txt", b"hello"), s.post_file("rgbd", "red_mug.npz", MUG.read_bytes())]
        assert [b[0] for b in bad] == [422, 400, 415, 400], bad
        assert s.get("/health")[0] == 200
    assert s.returncode == 0 and "Traceback" not in s.log


@pytest.mark.slow
def test_batch_images_folder_glob_and_a_corrupt_file(bovw_run, tmp_path):
    out, _ = bovw_run
    shots = tmp_path / "shots"
    shots.mkdir()
    for name in ("glass1.jpg", "glass2.jpg"):
        (shots / name).write_bytes((TRASH / "glass" / name).read_bytes())
    (shots / "broken.jpg").write_bytes(b"\xff\xd8\xff\xe0 not a jpeg")
    proc = run_in_process(predict_main, out / "export", "--images", shots, str(TRASH / "metal" / "metal1*.jpg"), MUG,
                          "--out", tmp_path / "pics")
    assert proc.returncode == 1, proc.stderr
    records = [json.loads(line) for line in proc.stdout.splitlines()]
    inputs = [Path(r["input"]).name for r in records]
    assert inputs[:3] == ["broken.jpg", "glass1.jpg", "glass2.jpg"] and inputs[-1] == "red_mug.npz"
    assert {"metal1.jpg", "metal10.jpg"} <= set(inputs) and len(inputs) == len(set(inputs))
    assert "not a readable image" in records[0]["error"] and all("result" in r for r in records[1:])
    assert len(records[-1]["result"]) == 1  # the capture's one object
    assert (tmp_path / "pics" / "glass1_objects.png").is_file()


@pytest.mark.slow  # the tiny scene_clutter run (about 30 s): not in the inner loop
def test_scene_export_plans_top_down_grasps_in_the_simulator(bovw_run, sim_boxes):
    """The physics benchmark's scene planner: the paper's pipeline on a rendered table of two
    boxes gives a top-down grasp on each, across its major axis, at its depth."""
    from graspkit.tasks.sim.planners import ScenePlanner
    from tests.helpers import sim_box_sensor

    out, _ = bovw_run
    sensor, where = sim_box_sensor(sim_boxes[1])
    grasps = ScenePlanner(out / "export").plan(sensor, np.random.default_rng(0))
    assert len(grasps) == 2
    tall, flat = sorted(grasps, key=lambda g: g.T_world_grasp[0, 3], reverse=True)
    assert tall.T_world_grasp[:3, 3] == pytest.approx(where["001_tall_box"] + [0, 0, 0.1 - 0.005], abs=0.01)
    assert flat.T_world_grasp[:2, 3] == pytest.approx(where["002_flat_box"][:2], abs=0.01)
    # the flat box is 4 cm along x and 8 cm along y: the jaws close along x, 4-5 cm apart
    assert abs(flat.T_world_grasp[0, 0]) == pytest.approx(1.0, abs=0.05) and 0.035 < flat.width < 0.055
    assert all(g.T_world_grasp[:3, 2] == pytest.approx([0, 0, -1]) for g in grasps)
    assert grasps[0] is tall  # the highest object first


@pytest.mark.slow  # the tiny scene_clutter run (about 30 s): not in the inner loop
def test_exported_segmenter_matches_its_checkpoint_and_predicts(bovw_run):
    """The export's learned segmenter: ONNX Runtime gives the checkpoint's maps on a real
    capture (any padded size), and predict runs the learned variant from the export alone."""
    import torch

    from graspkit.tasks.scene.predictor import ScenePredictor
    from graspkit.tasks.scene.segmenter import load_segmenter
    from models.instance_seg import InstanceSegModule
    from perception.grasp_pose import CameraConfig
    from perception.image_io import read_rgbd
    from perception.instance_seg import encode, pad_to

    out, _ = bovw_run
    folder = out / "export" / "segmenter"
    ckpt = torch.load(folder / "segmenter.ckpt", weights_only=True, map_location="cpu")
    module = InstanceSegModule(**ckpt["hyper_parameters"]).eval()
    module.load_state_dict(ckpt["state_dict"])
    c = read_rgbd(MUG)
    segmenter = load_segmenter(folder)
    x = pad_to(encode(c["rgb"], c["depth"], c["K"], segmenter.inputs, segmenter.stride))[None]
    with torch.no_grad():
        eager = module(torch.from_numpy(x)).numpy()
    onnx = segmenter.run(x)
    np.testing.assert_allclose(onnx, eager, atol=1e-4)
    predictor = ScenePredictor(out / "export")
    predictor.segmentation = {**predictor.segmentation, "variant": "learned"}
    objects = predictor.predict(c["rgb"], c["depth"], CameraConfig.from_dict({"K": c["K"]}))
    assert isinstance(objects, list) and all("grasp" in o for o in objects)


def test_the_segmenter_trains_with_the_runs_trainer_config(tmp_path):
    """The learned segmenter's training takes the run's trainer config (trainer=...: its device), with
    its own epochs, as every other task's fit does."""
    from omegaconf import OmegaConf

    from graspkit.tasks.scene.segmenter import make_trainer

    cfg = compose_train(tmp_path, "task=scene", "logger=none", "+trainer.precision=bf16-mixed")
    learned = OmegaConf.to_container(cfg.task.runner.segmentation.learned, resolve=True)
    assert learned["trainer"]["accelerator"] == cfg.trainer.accelerator == "cpu"
    trainer = make_trainer(learned, tmp_path)
    assert trainer.max_epochs == int(learned["max_epochs"]) and type(trainer.accelerator).__name__ == "CPUAccelerator"
    assert "bf16" in str(trainer.precision) and trainer.logger is None
