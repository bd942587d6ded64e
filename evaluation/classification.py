"""Classification metrics shared by the tasks: accuracy (strict and lenient), consistency
marks over repeats, confusion matrices (array and PNG)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from sklearn.metrics import ConfusionMatrixDisplay, confusion_matrix, precision_recall_fscore_support

CONSISTENT, MIXED, NEVER = "✓", "○", "×"


def lenient_correct(predictions: np.ndarray, accepted: list[frozenset[int]]) -> np.ndarray:
    """(R, N) bool: prediction within the object's accepted label set."""
    return np.array([[int(p) in accepted[i] for i, p in enumerate(row)] for row in predictions])


def mean_std(values) -> tuple[float, float]:
    values = np.asarray(values, dtype=float)
    return float(values.mean()), float(values.std())


def consistency_marks(correct: np.ndarray) -> list[str]:
    """Per object over repeats: ✓ always right, × never, ○ otherwise (paper Tables VII/VIII)."""
    rate = correct.mean(axis=0)
    return [CONSISTENT if r == 1 else NEVER if r == 0 else MIXED for r in rate]


def confusion(true: np.ndarray, predictions: np.ndarray, n_classes: int) -> np.ndarray:
    """Counts over all repeats: rows true class, columns predicted class. Entries below 0
    (samples a repeat did not test) are skipped."""
    true = np.asarray(true)
    preds = np.atleast_2d(predictions)
    tested = preds >= 0
    return confusion_matrix(np.broadcast_to(true, preds.shape)[tested], preds[tested], labels=np.arange(n_classes))


def per_class_precision_recall(matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-class precision and recall of a confusion matrix (0 where a class was never
    predicted / never present), as scikit-learn computes them."""
    n = len(matrix)
    true = np.repeat(np.repeat(np.arange(n), n), matrix.ravel())
    pred = np.repeat(np.tile(np.arange(n), n), matrix.ravel())
    precision, recall, _, _ = precision_recall_fscore_support(true, pred, labels=np.arange(n), zero_division=0)
    return precision, recall


def plot_confusion(matrix: np.ndarray, labels: list[str], path: Path, title: str = "") -> Path:
    """Row-normalised colours with the counts written in (scikit-learn's ConfusionMatrixDisplay)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    norm = matrix / np.clip(matrix.sum(axis=1, keepdims=True), 1, None)
    fig, ax = plt.subplots(figsize=(1.2 * len(labels) + 2, 1.2 * len(labels) + 1.5))
    disp = ConfusionMatrixDisplay(norm, display_labels=labels)
    disp.plot(ax=ax, cmap="Blues", colorbar=False, xticks_rotation=45, im_kw={"vmin": 0, "vmax": 1}, values_format=".2f")
    for (i, j), text in np.ndenumerate(disp.text_):  # the counts, not the row fractions
        text.set_text(f"{matrix[i, j]}")
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
