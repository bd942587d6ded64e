"""Runs any estimator (scikit-learn API, or a LightningModule behind LightningEstimator)
through a protocol's splits and collects out-of-fold predictions."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from tqdm.auto import tqdm


@dataclass
class ProtocolPredictions:
    predictions: np.ndarray  # (repeats, N) predicted class per object, -1 where untested
    probabilities: np.ndarray  # (repeats, N, C)


def run_protocol(make_estimator: Callable[[int], object], X, y, protocol, n_classes: int,
                 transductive_inputs: bool = False, desc: str = "cv") -> ProtocolPredictions:
    """`make_estimator(split_index)` gives a fresh, unfitted estimator for each split.

    With `transductive_inputs`, `fit` also receives the test inputs (never their labels):
    neural text models use them only to look words up in the pretrained embedding."""
    X = np.asarray(X, dtype=object)
    y = np.asarray(y)
    preds = np.full((protocol.n_repeats, len(y)), -1, dtype=int)
    probs = np.zeros((protocol.n_repeats, len(y), n_classes))
    for k, split in enumerate(tqdm(list(protocol.splits(y)), desc=desc, unit="fold", leave=False)):
        est = make_estimator(k)
        if transductive_inputs:
            est.fit(X[split.train], y[split.train], extra_X=X[split.test])
        else:
            est.fit(X[split.train], y[split.train])
        preds[split.repeat, split.test] = est.predict(X[split.test])
        proba = est.predict_proba(X[split.test])
        probs[split.repeat, split.test[:, None], np.asarray(est.classes_)[None, :]] = proba
    return ProtocolPredictions(preds, probs)
