"""export.py: re-exports a run from its checkpoint (the same predictions as train.py's export),
and refuses bad run folders and checkpoints in one line without leaving a half-written export."""

import json
import shutil

import pytest

from graspkit.errors import GraspkitError

from tests.helpers import ROOT, assert_one_line_error, compose_train, one_line_error_in_process, run_cli

TEXT = "a round fruit with a thick peel"


def train_run(run, *overrides):
    """train.py's run folder, trained in this process: its outputs and the config Hydra saves
    (train.py as a process: tests/test_train_runs.py)."""
    from omegaconf import OmegaConf

    from graspkit.training import train

    cfg = compose_train(run, *overrides)
    train(cfg)
    (run / ".hydra").mkdir()
    OmegaConf.save(cfg, run / ".hydra" / "config.yaml")
    return run


@pytest.fixture(scope="module")
def cnn_run(tmp_path_factory):
    return train_run(tmp_path_factory.mktemp("text_cnn_run"), "model=text_cnn", "model.module.members=1",
                     "model.module.channels=16", "task.protocol.n_splits=2", "task.protocol.n_repeats=1",
                     "trainer.max_epochs=3")


@pytest.fixture(scope="module")
def crop_run(tmp_path_factory):
    """A checkpoint of another task (scene crop CNN)."""
    return train_run(tmp_path_factory.mktemp("crop_cnn_run"), "task=scene", "model=crop_cnn_scratch", "data=trashnet",
                     "data.classes=[glass,metal]", "data.max_side=96", "data.image_size=32", "task.protocol.n_repeats=1",
                     "trainer.max_epochs=1", "logger=none")


def _predict(export):
    """predict.py's main in this process (the CLI as a process: tests/test_train_runs.py)."""
    from graspkit.notebook import predict

    return json.loads(predict(export, "--text", TEXT, "--json").stdout)["probabilities"]


@pytest.mark.slow
def test_export_from_checkpoint_predicts_like_the_run_export(cnn_run, tmp_path):
    proc = run_cli("export.py", cnn_run, "--out", tmp_path / "deploy")
    assert proc.returncode == 0, proc.stderr[-3000:]
    meta = json.loads((tmp_path / "deploy" / "model.json").read_text())
    assert meta["task"] == "text" and meta["model"] == "text_cnn"
    again, original = _predict(tmp_path / "deploy"), _predict(cnn_run / "export")
    assert again.keys() == original.keys()
    assert all(abs(again[k] - original[k]) < 1e-6 for k in again)


@pytest.mark.slow
def test_export_of_an_estimator_run(tmp_path):
    import export

    run = train_run(tmp_path / "run", "model=text_nb", "task.protocol.n_repeats=1", "task.protocol.n_splits=3")

    export.main([str(run), "--out", str(tmp_path / "deploy")])  # as a process: the test above
    assert _predict(tmp_path / "deploy") == _predict(run / "export")


def _copy_run(run, tmp_path):
    copy = tmp_path / "run"
    shutil.copytree(run, copy, ignore=shutil.ignore_patterns("export", "protocol_state"))
    return copy


@pytest.mark.slow
def test_bad_runs_and_checkpoints(cnn_run, crop_run, tmp_path):
    import export

    out = tmp_path / "deploy"
    assert_one_line_error(run_cli("export.py", tmp_path / "missing", "--out", out))  # as a real process
    (tmp_path / "empty").mkdir()
    one_line_error_in_process(export.main, tmp_path / "empty", "--out", out)  # the rest in this one

    broken_cfg = _copy_run(cnn_run, tmp_path / "a")
    (broken_cfg / ".hydra" / "config.yaml").write_text("task: [unclosed\n")
    one_line_error_in_process(export.main, broken_cfg, "--out", out)

    no_ckpt = _copy_run(cnn_run, tmp_path / "b")
    shutil.rmtree(no_ckpt / "checkpoints")
    assert "last.ckpt" in one_line_error_in_process(export.main, no_ckpt, "--out", out)

    truncated = _copy_run(cnn_run, tmp_path / "c")
    ckpt = truncated / "checkpoints" / "last.ckpt"
    ckpt.write_bytes(ckpt.read_bytes()[:2000])
    one_line_error_in_process(export.main, truncated, "--out", out)

    foreign = _copy_run(cnn_run, tmp_path / "d")  # a scene checkpoint in a text run
    shutil.copy(crop_run / "checkpoints" / "last.ckpt", foreign / "checkpoints" / "last.ckpt")
    one_line_error_in_process(export.main, foreign, "--out", out)

    assert not out.exists() and not list(tmp_path.glob("**/deploy.partial"))


@pytest.mark.parametrize("threads, expected", [("1", 1), ("3", 3), ("", 0)])
def test_an_onnx_session_runs_on_omp_num_threads_and_does_not_spin(monkeypatch, threads, expected):
    """ONNX Runtime sizes its pool by the cores, not OMP_NUM_THREADS: the exports' sessions take
    the thread count the benchmarks and a robot's launcher set (unset: ONNX Runtime's default, 0),
    and their threads sleep between runs instead of holding the cores the rest of a request needs."""
    from graspkit.export import onnx_session

    monkeypatch.setenv("OMP_NUM_THREADS", threads)
    options = onnx_session(ROOT / "data" / "grasp6d" / "export", "model.onnx").get_session_options()
    assert options.intra_op_num_threads == expected
    assert options.get_session_config_entry("session.intra_op.allow_spinning") == "0"


def test_onnx_threads_spin_only_when_asked(monkeypatch):
    from graspkit.export import onnx_session

    monkeypatch.setenv("GRASPKIT_ORT_SPIN", "1")
    options = onnx_session(ROOT / "data" / "grasp6d" / "export", "model.onnx").get_session_options()
    assert options.get_session_config_entry("session.intra_op.allow_spinning") == "1"
    monkeypatch.setenv("GRASPKIT_ORT_SPIN", "yes")
    with pytest.raises(GraspkitError, match="GRASPKIT_ORT_SPIN must be 0 or 1, not 'yes'"):
        onnx_session(ROOT / "data" / "grasp6d" / "export", "model.onnx")
