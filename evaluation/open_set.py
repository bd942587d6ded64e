"""Open-set recognition of scene crops: a classifier trained on known classes labels a crop
`unknown` when its confidence (the maximum softmax probability, the standard baseline of
Hendrycks & Gimpel, ICLR 2017) is below a threshold calibrated on held-out crops of the known
classes only: the threshold accepts `accept_known` of them (0.95: the usual TPR-95 point).
No unknown image is used to choose it.

Open-set accuracy counts a known crop right when it is accepted with the right class, and an
unknown crop right when it is rejected; it is reported over all evaluation crops and as the
mean of the two rates (the unknown set's size does not then weigh in). AUROC of the confidence
between held-out known and unknown crops says how well the score separates them at any
threshold.
"""

from __future__ import annotations

import numpy as np
from sklearn.metrics import roc_auc_score


def confidence(probabilities: np.ndarray) -> np.ndarray:
    return np.asarray(probabilities, float).max(axis=1)


def calibrate(known_probabilities: np.ndarray, accept_known: float = 0.95) -> float:
    """The confidence threshold that accepts `accept_known` of these known crops."""
    if not 0 < accept_known <= 1:
        raise ValueError(f"accept_known must be in (0, 1], not {accept_known}")
    scores = confidence(known_probabilities)
    if not scores.size:
        raise ValueError("no known crops to calibrate the threshold on")
    return float(np.quantile(scores, 1 - accept_known))


def open_set_scores(known_probabilities: np.ndarray, known_labels: np.ndarray, unknown_probabilities: np.ndarray,
                    threshold: float) -> dict:
    known_conf, unknown_conf = confidence(known_probabilities), confidence(unknown_probabilities)
    accepted = known_conf >= threshold
    known_right = accepted & (np.argmax(known_probabilities, axis=1) == np.asarray(known_labels))
    rejected = unknown_conf < threshold
    n_known, n_unknown = len(known_conf), len(unknown_conf)
    both = np.concatenate([np.ones(n_known), np.zeros(n_unknown)])
    return {
        "open_set_acc": float((known_right.sum() + rejected.sum()) / max(n_known + n_unknown, 1)),
        "open_set_balanced_acc": float((known_right.mean() + rejected.mean()) / 2),
        "known_acc": float(known_right.mean()),
        "known_accepted": float(accepted.mean()),
        "unknown_rejected": float(rejected.mean()),
        "auroc": float(roc_auc_score(both, np.concatenate([known_conf, unknown_conf]))),
        "threshold": float(threshold),
    }


def calibration_halves(labels: np.ndarray, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Indices of held-out crops split in two halves per class: calibration and evaluation."""
    rng = np.random.default_rng(seed)
    cal, ev = [], []
    for c in np.unique(labels):
        idx = rng.permutation(np.flatnonzero(labels == c))
        cal.append(idx[: len(idx) // 2])
        ev.append(idx[len(idx) // 2:])
    return np.sort(np.concatenate(cal)), np.sort(np.concatenate(ev))
