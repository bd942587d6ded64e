"""The purpose-map task through train.py's real configs (tiny limits), exports, predict.py on a
real image, and bad inputs."""

import json
import struct
import zlib

import cv2
import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from graspkit.training import train
from graspkit.predict import main as predict_main
from tests.helpers import ROOT, assert_one_line_error, compose_train, run_cli, run_in_process

TINY = ["task=purpose", "task.protocol.n_rounds=1"]
SMALL_GRID = ["task.runner.grid_cols=32", "task.runner.grid_rows=24"]


def compose_aff(tmp_path, *overrides):
    return compose_train(tmp_path, *TINY, *overrides)


@pytest.fixture(scope="module")
def svm_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("purpose_svm")
    return out, train(compose_aff(out, "model=purpose_svm"))


@pytest.fixture(scope="module")
def glm_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("grasp_glm")
    return out, train(compose_aff(out, "model=grasp_glm", *SMALL_GRID))


@pytest.fixture(scope="module")
def cnn_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("heatmap_cnn")
    return out, train(compose_aff(out, "model=heatmap_cnn_scratch", "trainer.max_epochs=1", *SMALL_GRID))


@pytest.fixture(scope="module")
def hammer_jpg(tmp_path_factory):
    from datamodules.umd import load_umd

    rgb = load_umd(ROOT / "data" / "umd_i" / "UMD_i.zip", ["hammer"])[0].rgb
    path = tmp_path_factory.mktemp("img") / "hammer.jpg"
    cv2.imwrite(str(path), rgb[:, :, ::-1])
    return path


def test_defaults_compose():
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=["task=purpose", "model=grasp_glm"])
    assert cfg.data.name == "umd_i" and cfg.task.protocol.n_rounds == 4
    assert cfg.model.estimator.features.grid_cols == 64 and cfg.model.estimator.features.grid_rows == 48
    assert cfg.optimized_metric == "eval/grasp_fpfn_mean"
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=["task=purpose", "model=purpose_svm"])
    assert cfg.optimized_metric == "eval/purpose_error_mean"


def test_svm_run_writes_table_ii(svm_run):
    out, value = svm_run
    metrics = json.loads((out / "metrics.json").read_text())
    assert value == metrics["eval/purpose_error_mean"] and 0 <= value < 35
    assert "eval/f1_cut" in metrics and "eval/grasp_fp_mean" not in metrics
    assert "Table II analogue" in (out / "tables.md").read_text()


@pytest.mark.slow  # the GLM run (about 20 s): not in the inner loop
def test_glm_run_writes_table_iii_and_overlays(glm_run):
    out, value = glm_run
    metrics = json.loads((out / "metrics.json").read_text())
    assert value == metrics["eval/grasp_fpfn_mean"]
    assert 0 <= metrics["eval/grasp_fp_mean"] <= 100 and 0 <= metrics["eval/grasp_fn_mean"] <= 100
    assert metrics["eval/grasp_maps_skipped"] == 5  # the test half of the 10 bowls
    assert "Table III analogue" in (out / "tables.md").read_text()
    assert len(list((out / "overlays").glob("*.png"))) > 20


def test_cnn_run_outputs(cnn_run):
    out, _ = cnn_run
    metrics = json.loads((out / "metrics.json").read_text())
    for key in ("eval/purpose_error_mean", "eval/grasp_fp_mean", "eval/fwb_macro", "eval/f1_pound"):
        assert key in metrics
    meta = json.loads((out / "export" / "model.json").read_text())
    assert meta["format"] == "onnx" and meta["outputs"] == ["purposes", "grasp_maps", "regions"]


@pytest.mark.slow
@pytest.mark.parametrize("run", ["svm_run", "glm_run", "cnn_run"])
def test_predict_on_a_real_image(request, tmp_path, hammer_jpg, run):
    out, _ = request.getfixturevalue(run)
    proc = run_cli("predict.py", out / "export", "--image", hammer_jpg, "--out", tmp_path, "--json")
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout)
    assert result["purposes"]
    if run != "svm_run":
        for p, g in result["grasp"].items():
            assert 0 <= g["x"] < 200 and 0 <= g["y"] < 200
        assert len(list(tmp_path.glob("hammer_*_grasp.png"))) == len(result["purposes"])


@pytest.mark.slow
def test_predict_any_image_size(cnn_run, tmp_path, hammer_jpg):
    out, _ = cnn_run
    big = tmp_path / "wide.png"
    cv2.imwrite(str(big), cv2.resize(cv2.imread(str(hammer_jpg)), (700, 300)))
    proc = run_in_process(predict_main, out / "export", "--image", big, "--json")
    assert proc.returncode == 0, proc.stderr
    g = next(iter(json.loads(proc.stdout)["grasp"].values()))
    assert 0 <= g["x"] < 700 and 0 <= g["y"] < 300


def _huge_png(path):
    """A PNG whose header declares 100000 x 100000 pixels (the data is a stub)."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    ihdr = struct.pack(">IIBBBBB", 100000, 100000, 8, 2, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b""))
    return path


@pytest.mark.slow
def test_bad_images_give_one_line_errors(cnn_run, tmp_path):
    out, _ = cnn_run
    bad = {}
    (tmp_path / "corrupt.jpg").write_bytes(b"\xff\xd8\xff garbage")
    bad["corrupt"] = tmp_path / "corrupt.jpg"
    (tmp_path / "empty.jpg").write_bytes(b"")
    bad["empty"] = tmp_path / "empty.jpg"
    cv2.imwrite(str(tmp_path / "gray.png"), np.full((50, 50), 100, np.uint8))
    bad["grayscale"] = tmp_path / "gray.png"
    cv2.imwrite(str(tmp_path / "deep.png"), np.full((50, 50, 3), 30000, np.uint16))
    bad["16-bit"] = tmp_path / "deep.png"
    bad["huge"] = _huge_png(tmp_path / "huge.png")
    bad["missing"] = tmp_path / "none.png"
    for i, (name, path) in enumerate(bad.items()):  # one as a real process, the rest in this one
        args = (out / "export", "--image", path, "--out", tmp_path / "maps")
        proc = run_cli("predict.py", *args) if i == 0 else run_in_process(predict_main, *args)
        assert_one_line_error(proc)
        assert not (tmp_path / "maps").exists(), name
