"""One table of bad inputs across the CLIs: each gives a one-line error, exit 2, and leaves no
half-written output (no --out folder; for train.py no metrics.json or export/)."""

import json
import shutil

import numpy as np
import pytest

from graspkit.predict import main as predict_main
from tests.helpers import ROOT, assert_one_line_error, compose_train, one_line_error_in_process, run_cli, run_in_process

REAL_IMAGE = sorted((ROOT / "data" / "caltech101_subset" / "cup").iterdir())[0]
MUG = ROOT / "data" / "rgbd_tabletop" / "red_mug.npz"
MESH = ROOT / "data" / "ycb_meshes" / "025_mug.ply"


@pytest.fixture(scope="module")
def cnn_export(tmp_path_factory):
    """A real ONNX export (text CNN, 1 epoch) to damage in different ways."""
    from graspkit.training import train

    out = tmp_path_factory.mktemp("cnn")
    train(compose_train(out, "model=text_cnn", "task.protocol.n_repeats=1", "task.protocol.n_splits=2",
                        "trainer.max_epochs=1", "logger=none"))
    return out / "export"


def _damaged(cnn_export, tmp_path, how):
    export = tmp_path / "export"
    shutil.copytree(cnn_export, export)
    meta = json.loads((export / "model.json").read_text())
    if how == "truncated_onnx":
        data = (export / "model.onnx").read_bytes()
        (export / "model.onnx").write_bytes(data[: len(data) // 2])
    elif how == "empty_onnx":
        (export / "model.onnx").write_bytes(b"")
    elif how == "missing_onnx":
        (export / "model.onnx").unlink()
    elif how == "claims_scene":  # another task's export under a scene model.json
        meta["task"] = "scene"
    elif how == "claims_shape3d":
        meta["task"] = "shape3d"
    elif how == "no_artifact_key":
        meta.pop("artifact", None)
    elif how == "unknown_task":
        meta["task"] = "juggling"
    elif how == "empty_vocab":
        (export / "vocab.json").write_text("[]")
    (export / "model.json").write_text(json.dumps(meta))
    return export


PREDICT_CASES = [
    ("truncated_onnx", ["--text", "a small hand tool"]),
    ("empty_onnx", ["--text", "a small hand tool"]),
    ("missing_onnx", ["--text", "a small hand tool"]),
    ("claims_scene", ["--image", str(REAL_IMAGE)]),
    ("claims_shape3d", ["--points", "__CLOUD__"]),
    ("no_artifact_key", ["--text", "a small hand tool"]),
    ("unknown_task", ["--text", "a small hand tool"]),
    ("empty_vocab", ["--text", "a small hand tool"]),
    ("intact", ["--image", str(REAL_IMAGE)]),  # a text export asked for an image
    ("intact", ["--mesh", str(MESH)]),
    ("intact", ["--rgbd", str(MUG)]),
    ("intact", ["--text", "\x01\x02\x7f"]),
    ("intact", ["--text", "   "]),
]


@pytest.mark.slow
@pytest.mark.parametrize("how,args", PREDICT_CASES, ids=[f"{h}-{a[0][2:]}" for h, a in PREDICT_CASES])
def test_predict_bad_input_table(cnn_export, tmp_path, how, args):
    export = _damaged(cnn_export, tmp_path, how)
    if "__CLOUD__" in args:
        cloud = tmp_path / "cloud.xyz"
        np.savetxt(cloud, np.random.default_rng(0).normal(size=(200, 3)))
        args = [str(cloud) if a == "__CLOUD__" else a for a in args]
    out = tmp_path / "out"
    if (how, args) == PREDICT_CASES[0]:  # the first case as a real process, the rest in this one
        assert_one_line_error(run_cli(ROOT / "predict.py", export, *args, "--out", out, "--json"))
    else:
        one_line_error_in_process(predict_main, export, *args, "--out", out, "--json")
    assert not out.exists()


@pytest.mark.slow
def test_predict_huge_text_is_fine(cnn_export):
    proc = run_in_process(predict_main, cnn_export, "--text", "a cup with a handle " * 3000, "--json")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["grasp"]


def _bad_arrays(tmp_path):
    rgb = np.zeros((48, 64, 3), np.uint8)
    K = np.array([[500.0, 0, 32], [0, 500.0, 24], [0, 0, 1]])
    cases = {
        "nan_depth": dict(rgb=rgb, depth=np.full((48, 64), np.nan, np.float32), K=K),
        "inf_depth": dict(rgb=rgb, depth=np.full((48, 64), np.inf, np.float32), K=K),
        "depth_shape": dict(rgb=rgb, depth=np.ones((10, 10), np.float32), K=K),
        "rgb_float": dict(rgb=rgb.astype(np.float64) + 0.5, depth=np.ones((48, 64), np.float32), K=K),
        "K_shape": dict(rgb=rgb, depth=np.ones((48, 64), np.float32), K=np.eye(4)),
        "K_nan": dict(rgb=rgb, depth=np.ones((48, 64), np.float32), K=np.full((3, 3), np.nan)),
        "no_rgb": dict(depth=np.ones((48, 64), np.float32), K=K),
    }
    paths = {}
    for name, arrays in cases.items():
        paths[name] = tmp_path / f"{name}.npz"
        np.savez(paths[name], **arrays)
    (tmp_path / "not_npz.npz").write_bytes(b"PK\x03\x04 not a zip")
    paths["not_npz"] = tmp_path / "not_npz.npz"
    return paths


@pytest.fixture(scope="module")
def shape3d_export(tmp_path_factory):
    from graspkit.training import train
    from tests.test_shape3d_runs import TINY

    out = tmp_path_factory.mktemp("shape3d")
    train(compose_train(out, *TINY, "model=eigenshape_euclid", "model.estimator.n_components=4"))
    return out / "export"


@pytest.mark.slow
def test_rgbd_capture_bad_arrays(shape3d_export, tmp_path):
    for name, path in _bad_arrays(tmp_path).items():
        one_line_error_in_process(predict_main, shape3d_export, "--rgbd", path, "--out", tmp_path / f"out_{name}")
        assert not (tmp_path / f"out_{name}").exists(), name


@pytest.mark.slow
def test_point_files_nan_inf_and_wrong_columns(shape3d_export, tmp_path):
    files = {
        "nan.xyz": "\n".join(["nan nan nan"] * 50),
        "inf.xyz": "\n".join(["inf 0 0"] * 50),
        "two_columns.xyz": "\n".join(["1 2"] * 50),
        "empty.xyz": "",
        "words.xyz": "hello world\n" * 20,
    }
    for name, text in files.items():
        (tmp_path / name).write_text(text)
        one_line_error_in_process(predict_main, shape3d_export, "--points", tmp_path / name)


TRAIN_CASES = [
    ["no_such_key=1"],
    ["model=no_such_model"],
    ["data.descriptions_path=/nonexistent/missing.csv"],
    ["+model.module.no_such_argument=3", "model=text_cnn"],
    ["task=shape3d", "model=text_svm"],
    ["task=purpose", "data=caltech_objects", "model=grasp_glm"],
    ["seed=not_a_number"],
    ["optimized_metric=cv/no_such_metric", "task.protocol.n_repeats=1", "export=false"],
    ["task=scene", "data.root=/nonexistent/images"],
    ["task=shape3d", "data.mesh_dir=/nonexistent/meshes"],
    ["task=purpose", "data.root=/nonexistent/UMD_i.zip"],
    ["model=text_cnn", "data.embeddings=/nonexistent/glove.txt"],
    ["data.embedding_dim=500", "model=text_svm_glove"],
    ["task=scene", "data.segment=watershed"],
    ["resume=true", "model=text_nb"],  # nothing saved in the run folder to resume from
    ["model=text_cnn", "data.train_documents=paragraphs"],
    ["model=text_svm", "data.vote_targets=true"],  # a neural-only option a classical model would ignore
    ["model=text_cnn", "model.module.members=0"],
    ["task=scene", "model=crop_cnn", "model.module.members=0"],
    ["task=scene", "model=crop_cnn", "model.module.members=two"],
    ["task=scene", "model=crop_cnn", "data.keep_aspect=maybe"],
]


# train.py as a user runs it (its own process, Hydra's main, the exit code) for a mistake of each
# kind: Hydra's (an unknown key) and a constructor's own check. The whole table runs the
# same train() through the same run_cli in this process (no 10 s of imports per case).
CLI_CASES = [["no_such_key=1"], ["model=text_cnn", "data.train_documents=paragraphs"]]  # a constructor's check, through Hydra


@pytest.mark.slow
@pytest.mark.parametrize("overrides", CLI_CASES, ids=[" ".join(o) for o in CLI_CASES])
def test_train_cli_bad_input(tmp_path, overrides):
    run = tmp_path / "run"
    proc = run_cli(ROOT / "train.py", *overrides, f"hydra.run.dir={run}")
    assert_one_line_error(proc)
    assert not (run / "metrics.json").exists() and not (run / "export").exists()
    if "data.train_documents=paragraphs" in overrides:  # a datamodule's own error, not Hydra's wrapper of it
        assert proc.stderr.startswith("error: data.train_documents must be one of"), proc.stderr


@pytest.mark.slow
@pytest.mark.parametrize("overrides", TRAIN_CASES, ids=[" ".join(o) for o in TRAIN_CASES])
def test_train_bad_input_table(tmp_path, overrides, capsys, monkeypatch):
    from graspkit.errors import run_cli as cli
    from graspkit.training import train

    monkeypatch.delenv("GRASPKIT_DEBUG", raising=False)
    run = tmp_path / "run"
    with pytest.raises(SystemExit) as exit_:
        cli(lambda: train(compose_train(run, *overrides)))
    assert exit_.value.code == 2
    lines = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), lines
    assert not (run / "metrics.json").exists() and not (run / "export").exists()


@pytest.mark.slow
def test_corrupt_image_in_a_dataset_folder(tmp_path):
    root = tmp_path / "images"
    for cls in ("cup", "wrench"):
        shutil.copytree(ROOT / "data" / "caltech101_subset" / cls, root / cls)
    (root / "cup" / "zz_broken.jpg").write_bytes(b"\xff\xd8\xff\xe0 not really a jpeg")
    run = tmp_path / "run"  # in this process (train.py's own process: the CLI cases above)
    from graspkit.training import train

    line = one_line_error_in_process(lambda argv: train(compose_train(run, "task=scene", f"data.root={root}")))
    assert "zz_broken.jpg" in line
    assert not (run / "metrics.json").exists()
