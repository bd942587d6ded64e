"""Evaluation protocols (splits), defined once and shared by every model of a task."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator

import numpy as np
from sklearn.model_selection import StratifiedKFold


@dataclass(frozen=True)
class Split:
    repeat: int
    fold: int
    train: np.ndarray
    test: np.ndarray


@dataclass
class RepeatedStratifiedKFold:
    """The paper's stratified k-fold CV, repeated with a different shuffle per repeat.

    Each object is tested exactly once per repeat, so per-repeat accuracy is over all objects
    and the spread over repeats measures the protocol's randomness (the paper's "converges to").
    """

    n_splits: int = 10
    n_repeats: int = 1
    seed: int = 0

    def splits(self, labels: np.ndarray) -> Iterator[Split]:
        labels = np.asarray(labels)
        smallest = np.bincount(labels).min() if len(labels) else 0
        if self.n_splits < 2 or smallest < self.n_splits:
            raise ValueError(
                f"stratified {self.n_splits}-fold CV needs at least {self.n_splits} objects per class "
                f"(smallest class has {smallest})"
            )
        for r in range(self.n_repeats):
            skf = StratifiedKFold(self.n_splits, shuffle=True, random_state=self.seed + r)
            for f, (train, test) in enumerate(skf.split(np.zeros(len(labels)), labels)):
                yield Split(r, f, train, test)

    def __len__(self) -> int:
        return self.n_splits * self.n_repeats
