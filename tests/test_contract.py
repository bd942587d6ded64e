"""The task contract, over every model config in conf/model (timm style: a new model config is
tested here without editing this file).

For each model: compose it with its task, the task's smoke overrides (graspkit.registry) and the
model config's own `smoke` list if it has one,
run one tiny protocol through the task runner, export (graspkit.training.fit_and_export), load the
export with `graspkit.load_export` and predict the task's example input through the public predict
path, and check that the export (ONNX or skops) gives the in-memory model's outputs on real inputs.
Nothing here names a task: a new task passes by its registry entry, runner and predictor."""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from hydra.utils import instantiate

import graspkit
from graspkit import registry
from graspkit.contracts import Predictor, TaskData, TaskRunner, outputs_of
from graspkit.model_factory import build_model
from graspkit.results import public
from graspkit.training import check_pairing, fit_and_export, instantiate_datamodule
from evaluation.protocols import FirstSplits as FirstSplit
from tests.helpers import ROOT, compose_train


def model_configs():
    out = []
    for path in sorted((ROOT / "conf" / "model").glob("*.yaml")):
        body = yaml.safe_load(path.read_text()) or {}
        if body.get("task") is not None:  # the per-task default aliases hold only `defaults:`
            marks = [pytest.mark.slow] if body.get("contract_test") == "slow" else []  # heavy fits: make test only
            out.append(pytest.param(path.stem, body["task"], id=path.stem, marks=marks))
    return out


def parity(est, predictor, dm) -> tuple[np.ndarray, np.ndarray]:
    """The in-memory model's and the export's raw outputs on two real training inputs, flattened
    over the outputs both give. One input at a time, as predict serves them: a batch's float32
    BLAS may round a feature 1e-6 apart, enough to flip an SVM's near-tied pairwise vote."""
    pairs = [(outputs_of(est, [x]), predictor.raw_outputs([x])) for x in list(dm.inputs[:2])]
    keys = sorted(set(pairs[0][0]) & set(pairs[0][1]))
    assert keys, (sorted(pairs[0][0]), sorted(pairs[0][1]))
    return tuple(np.concatenate([np.ravel(np.asarray(p[side][k], float)) for p in pairs for k in keys]) for side in (0, 1))


def test_every_task_fulfils_the_registry():
    names = list(registry.tasks())
    assert names[:4] == ["text", "purpose", "scene", "shape3d"]
    for spec in registry.tasks().values():
        assert (ROOT / "conf" / "task" / f"{spec.name}.yaml").is_file()
        assert (ROOT / "conf" / "experiment" / f"{spec.experiment}.yaml").is_file()
        assert spec.benchmark.is_file() and spec.notebook.is_file()
        assert spec.models() and spec.data(), spec.name
        assert set(spec.inputs) <= set(registry.INPUT_KINDS)
        kind, value = spec.example_input()
        assert kind in ("text", "object") or Path(value).is_file(), (spec.name, value)
        task_cfg = yaml.safe_load((ROOT / "conf" / "task" / f"{spec.name}.yaml").read_text())
        assert task_cfg["name"] == spec.name and task_cfg["runner"]["_target_"].startswith(spec.runner + ".")
    assert registry.get("affordance") is registry.get("purpose")  # exports written under the old name load
    with pytest.raises(Exception, match="unknown task 'nope'"):
        registry.get("nope")


@pytest.mark.parametrize("model,task", model_configs())
def test_model_config_contract(model, task, tmp_path):
    spec = registry.get(task)
    body = yaml.safe_load((ROOT / "conf" / "model" / f"{model}.yaml").read_text()) or {}
    own = body.get("smoke", [])
    # a model with a task config of its own (task_config) takes its own smoke only: the task's are its config's
    task_cfg = body.get("task_config", task)
    smoke = spec.smoke if task_cfg == task else ()
    cfg = compose_train(tmp_path / "run", f"task={task_cfg}", f"model={model}", *smoke, *own, "trainer.max_epochs=1",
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
    fitted = fit_and_export(runner, spec_model, dm, tmp_path / "export", cfg)
    folder, est = fitted.folder, fitted.estimator
    predictor = graspkit.load_export(folder)
    assert isinstance(predictor, Predictor) and predictor.meta["model"] == model
    kind, value = spec.example_input()
    result = predictor.predict_input(kind, value, {})
    assert public(result) is not None and predictor.describe(result)
    [batch] = predictor.predict_batch(kind, [value], {})
    assert public(batch) == public(result)
    saved = predictor.save(result, tmp_path / "pictures", "example")
    assert all(p.is_file() and p.stat().st_size > 0 for p in saved)

    # the export is the in-memory model
    ours, theirs = parity(est, predictor, dm)
    np.testing.assert_allclose(theirs, ours, atol=1e-4, rtol=1e-4)

    if spec_model.is_net:  # export.quantize=int8: the same net, static INT8, served alone
        import shutil

        import onnx

        from graspkit import export as ex

        shutil.copytree(folder, tmp_path / "int8")
        meta = ex.add_int8(tmp_path / "int8", est.calibration())
        graph = onnx.load(str(tmp_path / "int8" / meta["artifact"])).graph
        assert meta["artifact"] == "model.int8.onnx" and meta["quantization"]["calibration_inputs"] > 0
        assert {"QuantizeLinear", "DequantizeLinear"} <= {n.op_type for n in graph.node}
        assert any(t.data_type == onnx.TensorProto.INT8 for t in graph.initializer)  # the weights are int8
        quantized = graspkit.load_export(tmp_path / "int8")
        assert public(quantized.predict_input(kind, value, {})) is not None
        ours, theirs = parity(est, quantized, dm)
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


def test_the_net_estimator_follows_scikit_learn_conventions(tmp_path):
    """clone gives an unfitted twin that shares the template datamodule; a fit builds its fold in
    a copy of it, so two splits' estimators never see each other's training set."""
    from sklearn.base import clone

    spec = registry.get("text")
    cfg = compose_train(tmp_path / "run", "task=text", "model=text_cnn", *spec.smoke, "trainer.max_epochs=1", "logger=none")
    dm = instantiate_datamodule(cfg)
    dm.setup()
    est = build_model(cfg, dm).make(0)
    twin = clone(est)
    assert twin is not est and twin.datamodule is est.datamodule
    assert twin.get_params() == est.get_params()
    twin.set_params(seed=est.seed + 1)
    assert twin.seed == est.seed + 1 != clone(est).seed
    half = np.arange(len(dm.labels)) % 2 == 0
    est.fit(dm.texts[half], dm.labels[half])
    assert not hasattr(dm, "train_set") and est.datamodule_ is not dm  # the template is untouched
    assert len(est.datamodule_.train_set) > 0 and not hasattr(twin, "module_")
    assert est.predict_proba(list(dm.texts[~half][:3])).shape == (3, len(dm.label_names))
