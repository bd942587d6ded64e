"""Classification metrics shared by the tasks: accuracy (strict and lenient), consistency
marks over repeats, confusion matrices (array and PNG)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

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
    m = np.zeros((n_classes, n_classes), dtype=int)
    true = np.asarray(true)
    for row in np.atleast_2d(predictions):
        tested = row >= 0
        np.add.at(m, (true[tested], row[tested]), 1)
    return m


def per_class_precision_recall(matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    tp = np.diag(matrix).astype(float)
    precision = tp / np.clip(matrix.sum(axis=0), 1, None)
    recall = tp / np.clip(matrix.sum(axis=1), 1, None)
    return precision, recall


def plot_confusion(matrix: np.ndarray, labels: list[str], path: Path, title: str = "") -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    norm = matrix / np.clip(matrix.sum(axis=1, keepdims=True), 1, None)
    fig, ax = plt.subplots(figsize=(1.2 * len(labels) + 2, 1.2 * len(labels) + 1.5))
    ax.imshow(norm, cmap="Blues", vmin=0, vmax=1)
    ax.set_xticks(range(len(labels)), labels, rotation=45, ha="right")
    ax.set_yticks(range(len(labels)), labels)
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")
    for i in range(len(labels)):
        for j in range(len(labels)):
            ax.text(j, i, f"{matrix[i, j]}", ha="center", va="center", color="white" if norm[i, j] > 0.5 else "black")
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
