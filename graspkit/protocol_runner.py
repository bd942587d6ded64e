"""Runs any estimator (scikit-learn API, or a LightningModule behind LightningEstimator)
through a protocol's splits and collects out-of-fold predictions."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from tqdm.auto import tqdm

from graspkit.resume import ProtocolState


@dataclass
class ProtocolPredictions:
    predictions: np.ndarray  # (repeats, N) predicted class per object, -1 where untested
    probabilities: np.ndarray  # (repeats, N, C)


def run_protocol(make_estimator: Callable[[int], object], X, y, protocol, n_classes: int,
                 transductive_inputs: bool = False, desc: str = "cv",
                 state: ProtocolState | None = None) -> ProtocolPredictions:
    """`make_estimator(split_index)` gives a fresh, unfitted estimator for each split.

    With `transductive_inputs`, `fit` also receives the test inputs (never their labels):
    neural text models use them only to look words up in the pretrained embedding.
    With `state`, finished splits are saved as they finish and, on resume, read back instead
    of refitted; a Lightning estimator checkpoints the split it trains (`checkpoint_dir`)."""
    X = np.asarray(X, dtype=object)
    y = np.asarray(y)
    # disable=None: bars on terminals only; `with`: an error closes (clears) the bar first, so
    # the CLI's one-line error is the only line left on stderr.
    with tqdm(list(protocol.splits(y)), desc=desc, unit="fold", leave=False, disable=None) as bar:
        return _run_splits(bar, make_estimator, X, y, protocol, n_classes, transductive_inputs, state)


def _run_splits(splits, make_estimator, X, y, protocol, n_classes, transductive_inputs, state) -> ProtocolPredictions:
    preds = np.full((protocol.n_repeats, len(y)), -1, dtype=int)
    probs = np.zeros((protocol.n_repeats, len(y), n_classes))
    for k, split in enumerate(splits):
        saved = state.load(k, split.test) if state is not None else None
        if saved is not None:
            pred, proba, classes = saved["pred"], saved["proba"], saved["classes"]
        else:
            est = make_estimator(k)
            if state is not None and hasattr(est, "checkpoint_dir"):
                est.checkpoint_dir = state.checkpoint_dir(k)
            if transductive_inputs:
                est.fit(X[split.train], y[split.train], extra_X=X[split.test])
            else:
                est.fit(X[split.train], y[split.train])
            pred, proba, classes = est.predict(X[split.test]), est.predict_proba(X[split.test]), np.asarray(est.classes_)
            if state is not None:
                state.save(k, test=split.test, pred=pred, proba=proba, classes=classes)
        preds[split.repeat, split.test] = pred
        probs[split.repeat, split.test[:, None], np.asarray(classes)[None, :]] = proba
    return ProtocolPredictions(preds, probs)
