"""Real configs, composed with Hydra and run with tiny limits; train.py, multirun summary and
predict.py end to end, as a user runs them."""

import json

import pytest
import torch
from hydra import compose, initialize_config_dir

import graspkit.config  # noqa: F401  (registers the config resolvers)
from graspkit.training import train
from graspkit.cli import main as graspkit_main
from graspkit.predict import main as predict_main
from tests.helpers import ROOT, assert_one_line_error, compose_train, one_line_error_in_process, run_cli, run_in_process

TINY = ["task.protocol.n_repeats=1", "task.protocol.n_splits=3"]


def compose_cfg(tmp_path, *overrides):
    return compose_train(tmp_path, *TINY, *overrides)


@pytest.fixture(scope="module")
def svm_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("svm")
    value = train(compose_cfg(out, "model=text_svm"))
    return out, value


@pytest.fixture(scope="module")
def cnn_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cnn")
    value = train(compose_cfg(out, "model=text_cnn", "trainer.max_epochs=2"))
    return out, value


def test_default_config_is_text_svm():
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train")
    assert cfg.task.name == "text" and cfg.model.name == "text_svm"
    assert cfg.task.protocol.n_splits == 10 and cfg.optimized_metric == "cv/acc_lenient_mean"
    assert cfg.model.estimator.min_df == 2


def test_svm_run_outputs(svm_run):
    out, value = svm_run
    metrics = json.loads((out / "metrics.json").read_text())
    assert value == metrics["cv/acc_lenient_mean"]
    for key in ("cv/acc_lenient_mean", "cv/acc_lenient_std", "cv/acc_strict_mean", "cv/acc_strict_std"):
        assert 0.0 <= metrics[key] <= 1.0
    assert metrics["cv/acc_lenient_mean"] >= metrics["cv/acc_strict_mean"]
    assert metrics["cv/acc_lenient_mean"] > 0.6  # real signal even with 3 folds
    assert (out / "confusion_matrix.png").stat().st_size > 1000
    rows = (out / "per_object.csv").read_text().splitlines()
    assert len(rows) == 101 and rows[1].startswith("Acorn,")
    meta = json.loads((out / "export" / "model.json").read_text())
    assert meta["task"] == "text" and meta["format"] == "arrays" and meta["label_names"][0] == "lateral"
    assert (out / "export" / meta["skops_artifact"]).is_file()  # the scikit-learn pipeline beside the arrays


def test_cnn_run_checkpoint_and_onnx(cnn_run):
    out, value = cnn_run
    assert 0.0 <= value <= 1.0
    meta = json.loads((out / "export" / "model.json").read_text())
    assert meta["format"] == "onnx" and (out / "export" / "model.onnx").is_file()
    assert (out / "export" / "vocab.json").is_file()
    ckpt = torch.load(out / "checkpoints" / "last.ckpt", weights_only=True, map_location="cpu")
    assert "state_dict" in ckpt and "net.embedding.weight" in ckpt["state_dict"]
    assert (out / "csv").is_dir() and (out / "tensorboard").is_dir()
    # every CV split's training curve: loss and accuracy per epoch
    curves = sorted((out / "curves" / "cv").glob("split_*/metrics.csv"))
    assert len(curves) == 3  # TINY: 3 folds, 1 repeat
    rows = curves[0].read_text().splitlines()
    assert "train/loss" in rows[0] and "epoch" in rows[0] and len(rows) == 1 + 2  # header + 2 epochs


@pytest.mark.slow
@pytest.mark.parametrize("which", ["svm_run", "cnn_run"])
def test_predict_end_to_end(which, request):
    out, _ = request.getfixturevalue(which)
    proc = run_cli(ROOT / "predict.py", out / "export", "--text", "a writing instrument with an ink cartridge and a nib", "--json")
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout)
    assert result["grasp"] in ("lateral", "medium_wrap", "tripod", "writing_tripod")
    assert abs(sum(result["probabilities"].values()) - 1.0) < 1e-4
    proc = run_in_process(predict_main, out / "export", "--object", "sponge", "--json")
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout)
    # The household sponge (a substance you clean with), not the marine animal (sponge.n.04).
    assert result["synset"] == "sponge.n.01" and "grasp" in result


@pytest.mark.slow
def test_predict_bad_inputs(svm_run, tmp_path):
    out, _ = svm_run
    export = out / "export"
    from graspkit.predict import main

    assert_one_line_error(run_cli(ROOT / "predict.py", export, "--text", ""))  # as a real process
    for args in (["--text", "the of and"], ["--text", "qwxz blorfy"], ["--object", "xyzzyq"]):
        one_line_error_in_process(main, export, *args)
    one_line_error_in_process(main, tmp_path / "missing", "--text", "a pen")
    one_line_error_in_process(main, export)  # neither --text nor --object
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "model.json").write_text("{not json")
    one_line_error_in_process(main, broken, "--text", "a pen")
    (broken / "model.json").write_text(json.dumps({"task": "text", "artifact": "model.skops", "format": "skops", "label_names": ["a"]}))
    (broken / "model.skops").write_bytes(b"PK\x03\x04 truncated")
    one_line_error_in_process(main, broken, "--text", "a pen")
    (broken / "model.json").write_text(json.dumps({"task": "text", "artifact": "model.npz", "format": "arrays", "label_names": ["a"]}))
    (broken / "model.npz").write_bytes(b"PK\x03\x04 truncated")
    assert "not a readable tf-idf SVM export" in one_line_error_in_process(main, broken, "--text", "a pen")


@pytest.mark.slow
def test_multirun_writes_summary(tmp_path):
    sweep = tmp_path / "sweep"
    proc = run_cli(ROOT / "train.py", "-m", "model=text_nb,text_bm25", *TINY, "export=false", f"hydra.sweep.dir={sweep}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((sweep / "summary.json").read_text())
    assert [j["model"] for j in summary] == ["text_nb", "text_bm25"]
    assert all("cv/acc_lenient_mean" in j["metrics"] for j in summary)
    assert summary[0]["paper"]["cv/acc_lenient_mean"] == 0.69
    md = (sweep / "summary.md").read_text()
    assert "text_nb" in md and "0.69" in md
    per_object = (sweep / "per_object.md").read_text()
    assert "| Acorn |" in per_object


@pytest.mark.parametrize("trainer", ["gpu", "ddp"])
def test_trainer_variants_compose(trainer):
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=[f"trainer={trainer}", "model=text_cnn"])
    assert cfg.trainer._target_ == "lightning.Trainer"
    assert cfg.trainer.max_epochs == cfg.model.max_epochs == 10  # the model's, through the default trainer
    if trainer == "ddp":
        assert cfg.trainer.strategy == "ddp" and cfg.trainer.devices == 2
    else:
        assert cfg.trainer.precision == "16-mixed"


@pytest.mark.slow
def test_model_server_text(svm_run):
    """graspkit serve on a text export over real HTTP: health, info, good requests, malformed
    ones (4xx, server stays up), 8 concurrent clients with nothing lost or mixed up, clean stop."""
    from concurrent.futures import ThreadPoolExecutor

    import graspkit
    from graspkit.serve_client import LocalServer as Server

    out, _ = svm_run
    texts = [f"a {w} tool with a handle" for w in ("small", "long", "heavy", "thin", "round", "flat", "sharp", "soft")]
    local = graspkit.load_export(out / "export").predict_batch("text", texts)
    with Server(out / "export") as s:
        status, info = s.get("/info")
        assert status == 200 and info["model"]["task"] == "text"
        assert set(info["model"]["labels"]) == set(local[0]["probabilities"]) and info["model"]["inputs"] == ["text", "object"]
        status, body = s.post_json({"object": "sponge"})
        assert status == 200 and body["result"]["synset"] == "sponge.n.01"
        bad = [s.request("POST", "/predict", b"hello", "text/plain"),  # wrong content type
               s.request("POST", "/predict", b"", "application/json"),  # empty body
               s.request("POST", "/predict", b'{"text": ', "application/json"),  # truncated JSON
               s.post_json({"image": "x"}),  # an input of another task
               s.post_json({"text": "a pen", "object": "pen"}),  # two inputs
               s.post_json({"object": "xyzzyq"}),  # unknown word
               s.request("POST", "/predict", b"x" * (21 * 2**20), "application/json")]  # over 20 MiB
        assert [b[0] for b in bad] == [415, 400, 400, 400, 400, 422, 413]
        assert all(isinstance(b[1], dict) and b[1]["detail"] and "\n" not in b[1]["detail"] for b in bad)
        with ThreadPoolExecutor(8) as pool:
            served = list(pool.map(lambda t: s.post_json({"text": t}), texts))
        assert [r[0] for r in served] == [200] * 8
        assert [r[1]["result"] for r in served] == local  # each answer is its own text's
        assert s.get("/health")[0] == 200
    assert s.returncode == 0 and "Traceback" not in s.log


@pytest.mark.slow
def test_batch_predict_jsonl_with_a_bad_item(svm_run, tmp_path):
    """--objects-file: one JSON Lines record per name in order; the unknown word is an error
    record, the rest go on, and the exit code says one failed. The batch equals the one-by-one
    API results."""
    import graspkit

    out, _ = svm_run
    names = tmp_path / "names.txt"
    names.write_text("sponge\nxyzzyq\n\niron (for clothes)\nmouse\n")
    proc = run_in_process(predict_main, out / "export", "--objects-file", names)
    assert proc.returncode == 1 and proc.stderr.strip().splitlines() == ["error: 1 of 4 inputs failed (their records hold the reasons)"]
    records = [json.loads(line) for line in proc.stdout.splitlines()]
    assert [r["input"] for r in records] == ["sponge", "xyzzyq", "iron (for clothes)", "mouse"]
    assert "not a noun" in records[1]["error"] and "result" not in records[1]
    api = graspkit.load_export(out / "export")
    for r in (records[0], records[2], records[3]):
        assert r["result"] == api.predict_input("object", r["input"])
    assert records[2]["result"]["synset"] == "iron.n.04"
    texts = tmp_path / "texts.txt"
    texts.write_text("a writing instrument with a nib\na heavy tool for driving nails\n")
    proc = run_in_process(predict_main, out / "export", "--text-file", texts)
    assert proc.returncode == 0 and [json.loads(l)["result"]["grasp"] for l in proc.stdout.splitlines()] == \
        [api.predict_input("text", t)["grasp"] for t in texts.read_text().splitlines()]
    one_line_error_in_process(predict_main, out / "export", "--text-file", tmp_path / "missing.txt")
    one_line_error_in_process(predict_main, out / "export", "--text", "a pen", "--sense", "pen.n.01")


def test_predictor_api_imports_no_training_stack(svm_run):
    """Cold start: a skops export predicts without Lightning, Hydra, torch or the training code."""
    import subprocess
    import sys

    out, _ = svm_run
    code = ("import sys, graspkit; p = graspkit.load_export(sys.argv[1]); p.predict_input('text', 'a pen with a nib'); "
            "p.predict_input('object', 'stapler'); "
            "print(sorted(m for m in ('torch', 'lightning', 'hydra', 'graspkit.training', 'datamodules.text') if m in sys.modules))")
    proc = subprocess.run([sys.executable, "-c", code, str(out / "export")], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"


@pytest.mark.slow
def test_server_stops_on_sigint_when_its_parent_ignored_it(svm_run):
    """A process inherits an ignored SIGINT (here: this one's, as after Lightning's interrupt
    handling); `graspkit serve` still stops on Ctrl-C, with its workers."""
    import signal

    from graspkit.serve_client import LocalServer

    out, _ = svm_run
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with LocalServer(out / "export") as s:
            assert s.get("/health")[0] == 200
    finally:
        signal.signal(signal.SIGINT, previous)
    assert s.returncode == 0 and "Traceback" not in s.log


def test_graspkit_predict_from_another_folder(svm_run, tmp_path):
    """`graspkit predict` is the package's own command: it runs from any folder (no repository
    on sys.path) and prints what the API returns."""
    import graspkit

    out, _ = svm_run
    text = "a writing instrument with an ink cartridge and a nib"
    proc = run_cli("-m", "graspkit", "predict", out / "export", "--text", text, "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout) == graspkit.load_export(out / "export").predict_input("text", text)
    one_line_error_in_process(graspkit_main, "predict", tmp_path / "missing", "--text", "a pen")


@pytest.mark.slow
def test_serve_bad_arguments_are_one_line_errors(svm_run, tmp_path, monkeypatch):
    out, _ = svm_run
    assert_one_line_error(run_cli("-m", "graspkit", "serve", tmp_path / "missing"))  # as a real process
    one_line_error_in_process(graspkit_main, "serve", out / "export", "--port", "70000")
    one_line_error_in_process(graspkit_main, "serve")
    monkeypatch.setenv("GRASPKIT_ORT_SPIN", "yes")  # before any worker starts
    assert "GRASPKIT_ORT_SPIN must be 0 or 1" in one_line_error_in_process(graspkit_main, "serve", out / "export")


@pytest.mark.slow
def test_server_stops_on_sigterm_with_all_its_processes_and_frees_the_port(svm_run):
    """`kill -TERM` (systemd, Docker, Kubernetes): a request in flight gets its answer or a 503,
    then no process of the server's tree is alive within 15 s, and the port binds again."""
    import os
    import signal
    import socket
    import threading
    import time

    from graspkit.serve_client import LocalServer

    out, _ = svm_run
    server = LocalServer(out / "export", stop_signal=signal.SIGTERM)
    answers = []
    with server as s:
        assert s.post_json({"text": "a pen"})[0] == 200
        pgid = os.getpgid(s.proc.pid)

        def ask():
            try:
                answers.append(s.post_json({"text": "a cup"})[0])
            except OSError as exc:  # a dropped connection: neither an answer nor a 503
                answers.append(type(exc).__name__)

        in_flight = threading.Thread(target=ask)
        in_flight.start()
        time.sleep(0.05)
        started = time.monotonic()
    in_flight.join(timeout=20)
    assert answers and answers[0] in (200, 503), answers
    deadline = started + 15
    while time.monotonic() < deadline:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.2)
    else:
        os.killpg(pgid, signal.SIGKILL)
        pytest.fail("processes of the server's tree outlived SIGTERM by 15 s")
    assert server.returncode == 0 and "Traceback" not in server.log
    with socket.socket() as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind(("127.0.0.1", server.port))
