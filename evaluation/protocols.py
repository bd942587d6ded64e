"""Evaluation protocols (splits), defined once and shared by every model of a task.

Each is a scikit-learn CV splitter (`split(X, y, groups)` yields (train, test) index arrays,
`get_n_splits()`), so it also works in `cross_val_score` and friends; `splits(y, groups)`
yields the same splits with their repeat and fold numbers, which the protocol runner and the
per-repeat metrics use. The papers' protocols draw each repeat with its own seed (seed + r),
which scikit-learn's repeated splitters do not, so the splitting loops are written here over
sklearn's StratifiedKFold / StratifiedGroupKFold.
"""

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


class Protocol:
    """The scikit-learn splitter interface over `splits(y, groups)`."""

    def splits(self, y, groups=None) -> Iterator[Split]:  # pragma: no cover - every protocol defines it
        raise NotImplementedError

    def split(self, X=None, y=None, groups=None):
        for s in self.splits(y, groups):
            yield s.train, s.test

    def get_n_splits(self, X=None, y=None, groups=None) -> int:
        return len(self)


@dataclass
class RepeatedStratifiedKFold(Protocol):
    """The paper's stratified k-fold CV, repeated with a different shuffle per repeat.

    Each object is tested exactly once per repeat, so per-repeat accuracy is over all objects
    and the spread over repeats measures the protocol's randomness (the paper's "converges to").
    """

    n_splits: int = 10
    n_repeats: int = 1
    seed: int = 0

    def splits(self, labels: np.ndarray, groups=None) -> Iterator[Split]:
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


@dataclass
class BalancedHoldout(Protocol):
    """The scene paper's protocol (Sec. II-C): balance every class down to the smallest one
    (a random subset per repeat), then a stratified random split, `train_fraction` for
    training and the rest for testing; repeated `n_repeats` times with different seeds.
    Images left out by the balancing are neither trained on nor tested in that repeat."""

    train_fraction: float = 0.7
    n_repeats: int = 5
    seed: int = 0
    balance: bool = True

    def splits(self, labels: np.ndarray, groups=None) -> Iterator[Split]:
        labels = np.asarray(labels)
        classes, counts = np.unique(labels, return_counts=True)
        per_class = int(counts.min()) if self.balance else None
        if not 0.0 < self.train_fraction < 1.0:
            raise ValueError(f"train_fraction must be in (0, 1), got {self.train_fraction}")
        for r in range(self.n_repeats):
            rng = np.random.default_rng(self.seed + r)
            train, test = [], []
            for c in classes:
                idx = rng.permutation(np.flatnonzero(labels == c))
                if per_class is not None:
                    idx = idx[:per_class]
                n_train = int(round(self.train_fraction * len(idx)))
                if n_train < 1 or n_train >= len(idx):
                    raise ValueError(f"class {c} has {len(idx)} samples: too few for a {self.train_fraction:.0%} split")
                train.append(idx[:n_train])
                test.append(idx[n_train:])
            yield Split(r, 0, np.sort(np.concatenate(train)), np.sort(np.concatenate(test)))

    def __len__(self) -> int:
        return self.n_repeats


@dataclass
class CategoryHalves(Protocol):
    """The purpose paper's protocol (Sec. V): within every category the images are split at
    random into halves, one for training and one for testing; `n_rounds` rounds with fresh
    random splits. A category of n images gives ceil(n/2) to training and floor(n/2) to
    testing; a category with a single image is used for training only (never tested), and
    that is reported, not hidden (UMD-i's smallest categories have two images: one each)."""

    n_rounds: int = 4
    seed: int = 0

    @property
    def n_repeats(self) -> int:
        return self.n_rounds

    def splits(self, y=None, groups=None) -> Iterator[Split]:
        """`groups`: each image's category (the halves are drawn within categories)."""
        if groups is None:
            raise ValueError("CategoryHalves splits within categories: pass groups=categories")
        categories = np.asarray(groups)
        for r in range(self.n_rounds):
            rng = np.random.default_rng(self.seed + r)
            train, test = [], []
            for c in sorted(set(categories.tolist())):
                idx = rng.permutation(np.flatnonzero(categories == c))
                n_train = (len(idx) + 1) // 2
                train.append(idx[:n_train])
                test.append(idx[n_train:])
            yield Split(r, 0, np.sort(np.concatenate(train)), np.sort(np.concatenate(test)))

    def __len__(self) -> int:
        return self.n_rounds


@dataclass
class SeenObjectSplits(Protocol):
    """Seen-object protocol: every object is in training; per repeat, one random capture of
    each object (with at least two) is held out for testing."""

    n_repeats: int = 2
    seed: int = 0

    def splits(self, labels: np.ndarray, groups=None) -> Iterator[Split]:
        if groups is None:
            raise ValueError("SeenObjectSplits holds out captures per object: pass groups=object ids")
        groups = np.asarray(groups)
        for r in range(self.n_repeats):
            rng = np.random.default_rng(self.seed + r)
            test = []
            for g in sorted(set(groups.tolist())):
                idx = np.flatnonzero(groups == g)
                if len(idx) >= 2:
                    test.append(rng.choice(idx))
            test = np.sort(np.array(test, dtype=int))
            yield Split(r, 0, np.setdiff1d(np.arange(len(groups)), test), test)

    def __len__(self) -> int:
        return self.n_repeats


@dataclass
class UnseenObjectFolds(Protocol):
    """Unseen-object protocol: stratified group k-fold by object, so no capture of a test object
    is ever in training (scikit-learn StratifiedGroupKFold, shuffled)."""

    n_splits: int = 4
    seed: int = 0
    n_repeats: int = 1

    def splits(self, labels: np.ndarray, groups=None) -> Iterator[Split]:
        from sklearn.model_selection import StratifiedGroupKFold

        if groups is None:
            raise ValueError("UnseenObjectFolds splits by object: pass groups=object ids")
        sgkf = StratifiedGroupKFold(self.n_splits, shuffle=True, random_state=self.seed)
        for f, (train, test) in enumerate(sgkf.split(np.zeros(len(labels)), labels, groups)):
            yield Split(0, f, train, test)

    def __len__(self) -> int:
        return self.n_splits


@dataclass
class ImageKFold(Protocol):
    """Image-wise k-fold CV (the grasp-detection papers' "image-wise split"): images shuffled
    into `n_splits` folds, each tested once (scikit-learn KFold). With `by_group`, folds are by
    group instead (GroupKFold: object-wise, when the data names each image's object)."""

    n_splits: int = 5
    seed: int = 0
    by_group: bool = False
    n_repeats: int = 1

    def splits(self, y, groups=None) -> Iterator[Split]:
        from sklearn.model_selection import GroupKFold, KFold

        n = len(y)
        if self.n_splits < 2 or n < self.n_splits:
            raise ValueError(f"{self.n_splits}-fold CV needs at least {max(self.n_splits, 2)} images (got {n})")
        if self.by_group:
            if groups is None or len(set(np.asarray(groups).tolist())) < self.n_splits:
                raise ValueError(f"object-wise {self.n_splits}-fold CV needs at least {self.n_splits} groups")
            folds = GroupKFold(self.n_splits).split(np.zeros(n), groups=groups)
        else:
            folds = KFold(self.n_splits, shuffle=True, random_state=self.seed).split(np.zeros(n))
        for f, (train, test) in enumerate(folds):
            yield Split(0, f, train, test)

    def __len__(self) -> int:
        return self.n_splits


class FirstSplits(Protocol):
    """A protocol cut to its first `n` splits: a quick look at one fold (scripts/first_fold.py,
    the contract test), never a reported figure."""

    def __init__(self, protocol: Protocol, n: int = 1):
        self.protocol, self.n = protocol, int(n)
        self.n_repeats = 1

    def splits(self, y, groups=None) -> Iterator[Split]:
        for k, split in enumerate(self.protocol.splits(y, groups)):
            if k >= self.n:
                return
            yield split

    def __len__(self) -> int:
        return self.n


@dataclass
class GroupHoldout(Protocol):
    """One held-out share of the groups (scenes), scikit-learn's GroupShuffleSplit: the 6-DoF
    grasp net's validation on held-out train scenes, every grasp of a scene on one side."""

    test_size: float = 0.1
    seed: int = 0
    n_repeats: int = 1

    def splits(self, y, groups=None) -> Iterator[Split]:
        from sklearn.model_selection import GroupShuffleSplit

        n = len(y)
        groups = np.arange(n) if groups is None else np.asarray(groups)
        if len(set(groups.tolist())) < 2:
            raise ValueError("a held-out split needs at least 2 groups")
        train, test = next(GroupShuffleSplit(1, test_size=self.test_size, random_state=self.seed).split(np.zeros(n), groups=groups))
        yield Split(0, 0, train, test)

    def __len__(self) -> int:
        return 1
