"""The one protocol runner: any estimator (scikit-learn API, or a LightningModule behind
LightningEstimator) through a protocol's splits, with resume. Every task calls it.

Per split: a fresh estimator, `fit` on the training samples, the task's `predict_split` on the
test samples (a dict of arrays: class predictions, probabilities, maps). With a ProtocolState,
finished splits are saved as they finish and read back on resume instead of refitted; a
Lightning estimator checkpoints the split it trains (its `checkpoint_dir` parameter).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np
from tqdm.auto import tqdm

from evaluation.protocols import Split
from graspkit.resume import ProtocolState


@dataclass
class SplitOutputs:
    split: Split
    outputs: dict  # name -> array over the split's test samples


@dataclass
class ProtocolPredictions:
    predictions: np.ndarray  # (repeats, N) predicted class per object, -1 where untested
    probabilities: np.ndarray  # (repeats, N, C)
    splits: list | None = None  # the SplitOutputs behind them (a task's extra outputs)


def classify(est, X) -> dict:
    """`predict_split` of the classification tasks."""
    return {"pred": est.predict(X), "proba": est.predict_proba(X), "classes": np.asarray(est.classes_)}


def run_protocol(make_estimator: Callable[[int], object], X, y, protocol, *, groups=None,
                 predict_split: Callable[[object, np.ndarray], dict] = classify,
                 transductive_inputs: bool = False,
                 predict_train: Callable[[object, np.ndarray], dict] | None = None,
                 desc: str = "cv", state: ProtocolState | None = None) -> list[SplitOutputs]:
    """`make_estimator(split_index)` gives a fresh, unfitted estimator for each split;
    `protocol.splits(y, groups)` the splits. With `transductive_inputs`, `fit` also receives the
    test inputs (never their labels): neural text models use them only to look words up in the
    pretrained embedding. `predict_train(est, X_train)`, when given, gives outputs on the
    training samples, stored under `train_<name>` (for settings chosen on training data only,
    such as a decision threshold)."""
    X = np.asarray(X, dtype=object)
    y = np.asarray(y)
    # disable=None: bars on terminals only; `with`: an error closes (clears) the bar first, so
    # the CLI's one-line error is the only line left on stderr.
    with tqdm(list(protocol.splits(y, groups)), desc=desc, unit="split", leave=False, disable=None) as bar:
        return [_run_split(k, split, make_estimator, X, y, predict_split, transductive_inputs, predict_train, state)
                for k, split in enumerate(bar)]


def _run_split(k, split, make_estimator, X, y, predict_split, transductive_inputs, predict_train, state) -> SplitOutputs:
    saved = state.load(k, split.test) if state is not None else None
    if saved is not None:  # resume: this split finished before the run was stopped
        saved.pop("test", None)
        return SplitOutputs(split, saved)
    started = time.perf_counter()
    est = make_estimator(k)
    if state is not None and "checkpoint_dir" in (est.get_params(deep=False) if hasattr(est, "get_params") else {}):
        est.set_params(checkpoint_dir=state.checkpoint_dir(k), curve_dir=state.curve_dir(k))  # a net: resumable splits
    if transductive_inputs:
        est.fit(X[split.train], y[split.train], extra_X=X[split.test])
    else:
        est.fit(X[split.train], y[split.train])
    outputs = _predict(est, X, split, predict_split, predict_train)
    for name, twin in (state.variants if state is not None else {}).items():  # saved first: a saved split has its twins
        with est.variant(name, X[split.train]):
            twin.save(k, test=split.test, seconds=0.0, **_predict(est, X, split, predict_split, predict_train))
    if state is not None:  # with its time, so a resumed run's protocol time counts the splits it read back
        state.save(k, test=split.test, seconds=time.perf_counter() - started, **outputs)
    return SplitOutputs(split, outputs)


def _predict(est, X, split, predict_split, predict_train) -> dict:
    outputs = predict_split(est, X[split.test])
    if predict_train is not None:
        outputs.update({f"train_{name}": v for name, v in predict_train(est, X[split.train]).items()})
    return outputs


def class_predictions(results: list[SplitOutputs], n_repeats: int, n: int, n_classes: int) -> ProtocolPredictions:
    """Out-of-fold class predictions and probabilities, (repeats, N) and (repeats, N, C)."""
    preds = np.full((n_repeats, n), -1, dtype=int)
    probs = np.zeros((n_repeats, n, n_classes))
    for r in results:
        s, out = r.split, r.outputs
        preds[s.repeat, s.test] = out["pred"]
        probs[s.repeat, s.test[:, None], np.asarray(out["classes"])[None, :]] = out["proba"]
    return ProtocolPredictions(preds, probs, results)
