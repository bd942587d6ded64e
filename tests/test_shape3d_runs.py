"""The shape3d task through train.py's real configs (a few objects, tiny limits), its exports,
predict.py on a mesh, a real RGB-D capture and a cloud file, and bad inputs."""

import json

import numpy as np
import open3d as o3d
import pytest
from hydra import compose, initialize_config_dir

from graspkit.training import train
from graspkit.predict import main as predict_main
from tests.helpers import ROOT, assert_one_line_error, compose_train, one_line_error_in_process, run_cli, run_in_process

OBJECTS = "[003_cracker_box,025_mug,056_tennis_ball,030_fork,006_mustard_bottle,013_apple]"
TINY = ["task=shape3d", f"data.objects={OBJECTS}", "data.capture.n_views=2", "data.capture.sweep_deg=30",
        "task.runner.unseen.n_splits=2", "task.runner.seen.n_repeats=1", "data.n_points=128",
        f"data.cache_dir={ROOT / '.cache' / 'shape3d_tests'}"]
MUG = ROOT / "data" / "rgbd_tabletop" / "red_mug.npz"


def compose_3d(tmp_path, *overrides):
    return compose_train(tmp_path, *TINY, *overrides)


@pytest.fixture(scope="module")
def euclid_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("eigen")
    return out, train(compose_3d(out, "model=eigenshape_euclid", "model.estimator.n_components=4"))


@pytest.fixture(scope="module")
def pointnet_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("pointnet")
    return out, train(compose_3d(out, "model=pointnet", "trainer.max_epochs=2"))


def test_paper_experiment_composes():
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=["experiment=paper_shape3d", "data.capture.sweep_deg=180", "model=pointnet"])
    assert cfg.data.capture.n_views == 7 and cfg.task.name == "shape3d"
    assert cfg.optimized_metric == "eval/acc_unseen_mean"


def test_euclid_run_metrics(euclid_run):
    out, value = euclid_run
    m = json.loads((out / "metrics.json").read_text())
    assert value == m["eval/acc_unseen_mean"]
    assert m["eval/captures"] + m["eval/captures_failed"] == 12
    assert m["registration/rot_err_deg_mean"] < 3 and m["registration/trans_err_mm_mean"] < 5
    assert (out / "confusion_seen.png").is_file() and (out / "per_type.csv").is_file()


def test_pointnet_run_exports_onnx(pointnet_run):
    out, _ = pointnet_run
    meta = json.loads((out / "export" / "model.json").read_text())
    assert meta["format"] == "onnx" and meta["n_points"] == 128
    # PointNet's default export is its static INT8 net (model.int8.onnx served, model.onnx beside it)
    assert meta["artifact"] == "model.int8.onnx" and meta["fp32_artifact"] == "model.onnx"
    assert meta["quantization"]["mode"] == "int8" and (out / "export" / "model.onnx").is_file()


@pytest.mark.slow
@pytest.mark.parametrize("run", ["euclid_run", "pointnet_run"])
def test_predict_real_rgbd_capture(request, tmp_path, run):
    out, _ = request.getfixturevalue(run)
    args = (out / "export", "--rgbd", MUG, "--out", tmp_path, "--json")
    # the eigenshape export as a real process, PointNet's through the same code in this one
    proc = run_cli("predict.py", *args) if run == "euclid_run" else run_in_process(predict_main, *args)
    assert proc.returncode == 0, proc.stderr
    r = json.loads(proc.stdout)
    assert r["grasp_type"] in r["probabilities"] and r["points"] > 5000
    assert r["clusters_above_table"] == 1  # plane removal leaves the mug alone
    assert abs(sum(r["probabilities"].values()) - 1) < 1e-4
    assert (tmp_path / "red_mug_object.ply").is_file() and (tmp_path / "red_mug_object.png").is_file()


@pytest.mark.slow
def test_predict_mesh_and_points(euclid_run, tmp_path):
    out, _ = euclid_run
    proc = run_in_process(predict_main, out / "export", "--mesh", ROOT / "data" / "ycb_meshes" / "025_mug.ply", "--out", tmp_path, "--json")
    assert proc.returncode == 0, proc.stderr
    proc = run_in_process(predict_main, out / "export", "--points", tmp_path / "025_mug_object.ply", "--json")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["points"] > 100


@pytest.mark.slow
def test_bad_3d_inputs(euclid_run, tmp_path):
    out, _ = euclid_run
    empty = tmp_path / "empty.ply"
    o3d.io.write_point_cloud(str(empty), o3d.geometry.PointCloud())
    nan = tmp_path / "nan.npz"
    np.savez(nan, rgb=np.zeros((48, 64, 3), np.uint8), depth=np.full((48, 64), np.nan, np.float32), K=np.eye(3))
    wrong = tmp_path / "wrong.npz"
    np.savez(wrong, color=np.zeros((4, 4, 3), np.uint8))
    faceless = tmp_path / "faceless.ply"
    o3d.io.write_point_cloud(str(faceless), o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.random.rand(50, 3))))
    cases = [("--points", empty), ("--rgbd", nan), ("--rgbd", wrong), ("--mesh", faceless), ("--mesh", tmp_path / "nope.ply")]
    from graspkit.predict import main

    for i, (flag, path) in enumerate(cases):
        args = (out / "export", flag, path, "--out", tmp_path / "o")
        if i == 0:  # one as a real process, the rest through the same code in this one
            assert_one_line_error(run_cli("predict.py", *args))
        else:
            one_line_error_in_process(main, *args)
        assert not (tmp_path / "o").exists(), (flag, path)
