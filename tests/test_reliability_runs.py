"""Runs that must survive the real world: determinism, kill-and-resume, DDP with two processes."""

import json
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
import torch

from tests.helpers import ROOT, run_cli

# A real Lightning model under the real protocol, small enough for CI: 2 folds, 1 repeat, one
# 16-channel net (the default is an ensemble of three 32-channel nets).
CNN_RUN = ["train.py", "model=text_cnn", "model.module.members=1", "model.module.channels=16",
           "task.protocol.n_splits=2", "task.protocol.n_repeats=1", "trainer.max_epochs=8", "export=false",
           "logger=none", "split_checkpoint_every=2"]


def _metrics(run: Path) -> dict:
    return json.loads((run / "metrics.json").read_text())


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    run = tmp_path_factory.mktemp("uninterrupted")
    proc = run_cli(*CNN_RUN, f"hydra.run.dir={run}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    return run


@pytest.mark.slow
def test_run_killed_mid_training_resumes_to_the_same_metrics(uninterrupted, tmp_path):
    """Also the seed's determinism: the killed run trains split 0 afresh in a second process, and
    the resumed run's metrics and predictions equal the uninterrupted run's to the bit."""
    ckpt = tmp_path / "protocol_state" / "cv" / "split_001" / "last.ckpt"
    proc = subprocess.Popen([sys.executable, *CNN_RUN, f"hydra.run.dir={tmp_path}"], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 600
    while not ckpt.exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)  # no clean-up of any kind: as a lost node or OOM kill
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, "the run ended before it could be killed mid-split"
    assert not (tmp_path / "metrics.json").exists()
    killed_at = torch.load(ckpt, weights_only=True)["epoch"]
    assert 0 < killed_at < 8  # stopped inside the second split's training
    assert (tmp_path / "protocol_state" / "cv" / "split_000.npz").is_file()

    resumed = run_cli(*CNN_RUN, f"hydra.run.dir={tmp_path}", "resume=true")
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    assert _metrics(tmp_path) == _metrics(uninterrupted)
    np.testing.assert_array_equal(np.load(tmp_path / "cv_predictions.npy"), np.load(uninterrupted / "cv_predictions.npy"))
    # the protocol time counts the split the killed run finished, as that split took it
    with np.load(tmp_path / "protocol_state" / "cv" / "split_000.npz") as z:
        first = float(z["seconds"])
    assert 0 < first <= json.loads((tmp_path / "timing.json").read_text())["time/cv_seconds"]


def test_a_resumed_protocol_counts_the_time_of_the_splits_it_reads_back(tmp_path):
    from graspkit.resume import ProtocolState

    test = np.arange(3)
    ProtocolState(tmp_path, resume=False).save(0, test=test, seconds=2.5, pred=np.ones(3))
    np.savez(tmp_path / "split_001.npz", test=test, pred=np.zeros(3))  # saved before split times were kept
    state = ProtocolState(tmp_path, resume=True)
    assert sorted(state.load(0, test)) == ["pred", "test"]
    assert state.load(1, test) is not None
    assert state.resumed_seconds == 2.5 and state.untimed == 1


@pytest.mark.slow
def test_ddp_two_cpu_processes_leave_one_set_of_outputs(tmp_path):
    before = set(Path(tempfile.gettempdir()).glob("graspkit-rank*"))
    proc = run_cli("train.py", "model=text_cnn", "model.module.members=1", "model.module.channels=16",
                   "trainer=ddp", "trainer.accelerator=cpu", "trainer.devices=2", "task.protocol.n_splits=2", "task.protocol.n_repeats=1", "trainer.max_epochs=2",
                   f"hydra.run.dir={tmp_path}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (tmp_path / "train_ddp_process_1.log").is_file()  # a second rank really ran
    assert len(list(tmp_path.rglob("metrics.json"))) == 1
    assert len(list(tmp_path.rglob("model.onnx"))) == 1
    assert sorted(p.name for p in (tmp_path / "protocol_state" / "cv").iterdir()) == ["split_000.npz", "split_001.npz"]
    assert set(Path(tempfile.gettempdir()).glob("graspkit-rank*")) == before  # rank 1's scratch removed
    assert _metrics(tmp_path)["cv/repeats"] == 1


@pytest.mark.slow
def test_ddp_inside_a_local_multirun_is_a_one_line_error(tmp_path):
    from tests.helpers import assert_one_line_error

    proc = run_cli("train.py", "-m", "model=text_cnn", "trainer=ddp", "trainer.accelerator=cpu",
                   f"hydra.sweep.dir={tmp_path}")
    assert_one_line_error(proc)
    assert "multirun" in proc.stderr


def test_every_checkpoint_load_is_weights_only():
    """torch.load and Trainer.fit(ckpt_path=...) in the project's code all pass weights_only=True
    (a pickle in a checkpoint is never executed)."""
    import ast

    calls = []
    for folder in ("graspkit", "models", "datamodules", "evaluation", "perception", "scripts", "benchmarks"):
        for path in (ROOT / folder).rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text())):
                if not isinstance(node, ast.Call):
                    continue
                func = node.func
                is_torch_load = isinstance(func, ast.Attribute) and func.attr == "load" and \
                    isinstance(func.value, ast.Name) and func.value.id == "torch"
                kwargs = {k.arg: k.value for k in node.keywords}
                if is_torch_load or "ckpt_path" in kwargs:
                    calls.append((path.name, node.lineno))
                    flag = kwargs.get("weights_only")
                    assert isinstance(flag, ast.Constant) and flag.value is True, f"{path}:{node.lineno}"
    for path in (ROOT / "train.py", ROOT / "predict.py", ROOT / "export.py"):
        assert "pickle" not in path.read_text()
    assert calls  # the resume path is among them


def test_a_resumed_sweep_starts_the_jobs_it_had_not_reached(tmp_path, monkeypatch):
    """resume=true: in a sweep folder where other jobs saved their splits, a job with nothing saved
    starts from the beginning; a single run (or a sweep folder with nothing saved) is an error."""
    from omegaconf import OmegaConf

    from graspkit import training
    from graspkit.errors import GraspkitError

    job = tmp_path / "2_crop_cnn"
    cfg = OmegaConf.create({"resume": True, "paths": {"output_dir": str(job)}})
    monkeypatch.setattr(training, "is_multirun", lambda: True)
    with pytest.raises(GraspkitError, match="holds no saved run"):
        training.check_resume(cfg)  # nothing saved anywhere in the sweep: a mistyped folder
    (tmp_path / "0_bovw_svm" / "protocol_state").mkdir(parents=True)
    training.check_resume(cfg)
    monkeypatch.setattr(training, "is_multirun", lambda: False)
    with pytest.raises(GraspkitError, match="holds no saved run"):
        training.check_resume(cfg)
