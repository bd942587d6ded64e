"""The task contract, over every model config in conf/model (timm style: a new model config is
tested here without editing this file).

For each model: compose it with its task, the task's smoke overrides (graspkit.registry) and the
model config's own `smoke` list if it has one,
run one tiny protocol through the task runner, export, load the export with
`graspkit.load_export` and predict through the public predict path, and check that the export
(ONNX or skops) gives the in-memory model's outputs on real inputs."""

import math
import zipfile

import numpy as np
import pytest
import yaml
from hydra.utils import instantiate

import graspkit
from graspkit import registry
from graspkit.contracts import Predictor, TaskData, TaskRunner
from graspkit.model_factory import build_model
from graspkit.results import public
from graspkit.training import check_pairing, instantiate_datamodule
from evaluation.protocols import FirstSplits as FirstSplit
from tests.helpers import ROOT, compose_train


def model_configs():
    out = []
    for path in sorted((ROOT / "conf" / "model").glob("*.yaml")):
        task = (yaml.safe_load(path.read_text()) or {}).get("task")
        if task is not None:  # the per-task default aliases hold only `defaults:`
            out.append(pytest.param(path.stem, task, id=path.stem))
    return out


def example_input(task: str, tmp_path):
    """A real input of each task's first predict kind."""
    if task == "text":
        return "text", "a writing instrument with an ink cartridge and a nib"
    if task == "scene":
        return "image", str(ROOT / "data" / "trashnet_subset" / "metal" / "metal1.jpg")
    if task == "shape3d":
        return "mesh", str(ROOT / "data" / "ycb_meshes" / "025_mug.ply")
    if task == "purpose":
        with zipfile.ZipFile(ROOT / "data" / "umd_i" / "UMD_i.zip") as z:
            name = next(n for n in sorted(z.namelist()) if "/hammer_01/" in n and n.endswith("_rgb.jpg"))
            (tmp_path / "hammer.jpg").write_bytes(z.read(name))
        return "image", str(tmp_path / "hammer.jpg")
    if task == "grasp2d":
        return "image", str(ROOT / "data" / "cornell" / "01" / "pcd0101r.png")
    raise AssertionError(f"no example input for task {task}: add one here")


def parity(task: str, runner, predictor, dm):
    """(in-memory outputs, export outputs) on real training inputs."""
    est = runner.fitted_
    if task == "text":
        texts = list(dm.texts[:4])
        return est.predict_proba(texts), predictor._predict(texts)
    if task == "scene":
        crops = list(dm.inputs[:4])
        return est.predict_proba(crops), predictor.classify(crops)
    if task == "shape3d":
        p = predictor.predict(dm.inputs[0])["probabilities"]
        return est.predict_proba(dm.inputs[:1])[0], np.array([p[n] for n in dm.label_names])
    if task == "purpose":
        from graspkit.tasks.purpose.runner import predict_outputs

        kind = "lightning" if hasattr(est, "module_") else "estimator"
        ours = predict_outputs(est, kind, dm.inputs[:1])
        theirs = predictor._run(dm.inputs[0])
        keys = sorted(set(ours) & set(theirs))
        assert keys, (ours.keys(), theirs.keys())
        return np.concatenate([np.ravel(ours[k]) for k in keys]), np.concatenate([np.ravel(theirs[k]) for k in keys])
    if task == "grasp2d":
        x = dm.encode(dm.inputs[:2])
        return est.module_.predict_outputs(x)["maps"], predictor.session.run(None, {"images": x.numpy()})[0]
    raise AssertionError(f"no parity check for task {task}: add one here")


def test_every_task_fulfils_the_registry():
    names = list(registry.tasks())
    assert names[:4] == ["text", "purpose", "scene", "shape3d"]
    for spec in registry.tasks().values():
        assert (ROOT / "conf" / "task" / f"{spec.name}.yaml").is_file()
        assert (ROOT / "conf" / "experiment" / f"{spec.experiment}.yaml").is_file()
        assert spec.benchmark.is_file() and spec.notebook.is_file()
        assert spec.models() and spec.data(), spec.name
        assert set(spec.inputs) <= set(registry.INPUT_KINDS)
        task_cfg = yaml.safe_load((ROOT / "conf" / "task" / f"{spec.name}.yaml").read_text())
        assert task_cfg["name"] == spec.name and task_cfg["runner"]["_target_"].startswith(spec.runner + ".")
    assert registry.get("affordance") is registry.get("purpose")  # exports written under the old name load
    with pytest.raises(Exception, match="unknown task 'nope'"):
        registry.get("nope")


@pytest.mark.parametrize("model,task", model_configs())
def test_model_config_contract(model, task, tmp_path):
    spec = registry.get(task)
    own = (yaml.safe_load((ROOT / "conf" / "model" / f"{model}.yaml").read_text()) or {}).get("smoke", [])
    cfg = compose_train(tmp_path / "run", f"task={task}", f"model={model}", *spec.smoke, *own, "trainer.max_epochs=1",
                        "logger=none", "export.quantize=fp32")  # parity to 1e-4 first; the INT8 export below
    check_pairing(cfg)
    dm = instantiate_datamodule(cfg)
    dm.setup()
    assert isinstance(dm, TaskData)
    runner = instantiate(cfg.task.runner)
    assert isinstance(runner, TaskRunner) and runner.name == task
    spec_model = build_model(cfg, dm)
    protocol = instantiate(cfg.task.protocol) if cfg.task.get("protocol") else None
    if protocol is not None:
        protocol = FirstSplit(protocol)
    else:  # a runner that holds its own protocols (shape3d: seen and unseen objects)
        for key in ("seen", "unseen"):
            setattr(runner, key, FirstSplit(getattr(runner, key)))

    # one tiny fold through the runner: metrics that are numbers, the headline metric among them
    out = tmp_path / "run"
    out.mkdir(parents=True, exist_ok=True)
    metrics = runner.evaluate(runner.cross_validate(spec_model, dm, protocol), dm, out, model)
    assert cfg.optimized_metric in metrics
    assert all(isinstance(v, (int, float)) and not (isinstance(v, float) and math.isnan(v))
               for k, v in metrics.items() if k == cfg.optimized_metric)

    # export, load it through the public API, predict a real input
    folder = runner.fit_and_export(spec_model, dm, tmp_path / "export", cfg)
    predictor = graspkit.load_export(folder)
    assert isinstance(predictor, Predictor) and predictor.meta["model"] == model
    kind, value = example_input(task, tmp_path)
    assert kind in spec.inputs
    result = predictor.predict_input(kind, value, {})
    assert public(result) is not None and predictor.describe(result)
    [batch] = predictor.predict_batch(kind, [value], {})
    assert public(batch) == public(result)
    saved = predictor.save(result, tmp_path / "pictures", "example")
    assert all(p.is_file() and p.stat().st_size > 0 for p in saved)

    # the export is the in-memory model
    ours, theirs = parity(task, runner, predictor, dm)
    np.testing.assert_allclose(np.asarray(theirs, float), np.asarray(ours, float), atol=1e-4, rtol=1e-4)

    if spec_model.kind == "lightning":  # export.quantize=int8: the same net, static INT8, served alone
        import shutil

        import onnx

        from graspkit import export as ex

        shutil.copytree(folder, tmp_path / "int8")
        meta = ex.add_int8(tmp_path / "int8", runner.fitted_.calibration())
        graph = onnx.load(str(tmp_path / "int8" / meta["artifact"])).graph
        assert meta["artifact"] == "model.int8.onnx" and meta["quantization"]["calibration_inputs"] > 0
        assert {"QuantizeLinear", "DequantizeLinear"} <= {n.op_type for n in graph.node}
        assert any(t.data_type == onnx.TensorProto.INT8 for t in graph.initializer)  # the weights are int8
        quantized = graspkit.load_export(tmp_path / "int8")
        assert public(quantized.predict_input(kind, value, {})) is not None
        ours, theirs = (np.ravel(np.asarray(v, float)) for v in parity(task, runner, quantized, dm))
        # close to the fp32 net, not equal: within half the outputs' spread (unrelated outputs of the same
        # spread differ by 1.1 of it); the protocols' fp32/int8 figures: docs/experiments/quantization.md
        assert np.abs(ours - theirs).mean() <= 0.5 * ours.std() + 0.01, (np.abs(ours - theirs).mean(), ours.std())


def test_help_lists_every_task_model_data_and_experiment():
    text = registry.help_text()
    for spec in registry.tasks().values():
        assert f"task={spec.name}:" in text
        for name in [*spec.models(), *spec.data()]:
            assert f"={name} " in text
    for path in (ROOT / "conf" / "experiment").glob("*.yaml"):
        assert path.stem in text


@pytest.mark.slow
def test_train_help_is_the_registry_help():
    from tests.helpers import run_cli

    proc = run_cli("train.py", "--help")
    assert proc.returncode == 0, proc.stderr
    assert "task=purpose:" in proc.stdout and "model=heatmap_cnn" in proc.stdout and "paper_scene" in proc.stdout


def test_protocols_are_scikit_learn_splitters():
    from sklearn.linear_model import LogisticRegression
    from sklearn.model_selection import cross_val_score

    from evaluation.protocols import BalancedHoldout, CategoryHalves, RepeatedStratifiedKFold, UnseenObjectFolds

    rng = np.random.default_rng(0)
    y = np.repeat([0, 1, 2], 12)
    X = rng.normal(size=(len(y), 4)) + y[:, None]
    groups = np.repeat(np.arange(12), 3)
    for cv, n in ((RepeatedStratifiedKFold(3, 2, seed=0), 6), (BalancedHoldout(0.7, 2, seed=0), 2),
                  (UnseenObjectFolds(3, seed=0), 3)):
        assert cv.get_n_splits() == n
        scores = cross_val_score(LogisticRegression(), X, y, cv=cv, groups=groups)
        assert len(scores) == n and scores.mean() > 0.5
        for (train, test), split in zip(cv.split(X, y, groups), cv.splits(y, groups)):
            assert np.array_equal(train, split.train) and np.array_equal(test, split.test)
    halves = list(CategoryHalves(2, seed=0).split(X, y, groups=y))
    assert len(halves) == 2 and all(len(set(tr) & set(te)) == 0 for tr, te in halves)
