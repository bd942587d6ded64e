"""The purpose paper's two classical models, scikit-learn style.

PurposeSVM: shape-context descriptor (perception/shape_context.py) -> one-vs-all SVMs, one per
purpose (multi-label purpose detection). Scores are a logistic squashing of the SVM decision
value (monotone in the margin; SVC's Platt scaling is deprecated in scikit-learn 1.9).

GraspGLM: Saxena-style 51-d cell features (perception/texture_features.py) -> one logistic
regression (a generalized linear model with logit link) per purpose, over the grid cells of
training images. Images of a purpose are weighted `match_weight`; images of other purposes,
labelled with their own grasp map, `other_weight` (the paper's weighting of categories whose
intrinsic purpose matches vs. not; 0 leaves them out). A purpose that no training image
has learns from every object's own grasp region (weight 1). The map is normalised by its maximum
and `threshold` gives grasp cells.

Inputs are lists of RGB uint8 images (extra channels, such as depth, are ignored); targets
are per-image dicts from datamodules.purpose.
"""

from __future__ import annotations

import hashlib

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.linear_model import LogisticRegression
from sklearn.multiclass import OneVsRestClassifier
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC

from datamodules.umd import PURPOSES
from perception.errors import GraspkitError
from perception.shape_context import ShapeContext
from perception.texture_features import CellFeatures, cell_labels


def rgb_of(image: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(image[..., :3]).astype(np.uint8, copy=False)


class PurposeSVM(BaseEstimator):
    outputs = ("purposes",)

    def __init__(self, shape_context: dict | None = None, C: float = 1.0, kernel: str = "rbf",
                 gamma: str | float = "scale", class_weight: str | None = "balanced", standardize: bool = True):
        self.shape_context = shape_context
        self.standardize = standardize
        self.C = C
        self.kernel = kernel
        self.gamma = gamma
        self.class_weight = class_weight

    def _describe(self, images) -> np.ndarray:
        sc = ShapeContext(**(self.shape_context or {}))
        return np.stack([sc(rgb_of(im)) for im in images])

    def fit(self, images, targets):
        X = self._describe(images)
        # per-bin standardisation: the RBF kernel then weighs rare outer bins like common ones
        self.scaler_ = StandardScaler().fit(X) if self.standardize else None
        X = self.scaler_.transform(X) if self.scaler_ is not None else X
        Y = np.stack([t["purposes"] for t in targets]).astype(bool)
        # A purpose every (or no) training image has gets a constant decision of +1 (-1): an SVM
        # needs both classes. The others: one-vs-all SVMs, one per purpose (the paper's).
        self.varies_ = Y.any(axis=0) & ~Y.all(axis=0)
        self.constant_ = np.where(Y[0], 1.0, -1.0)
        svm = SVC(C=self.C, kernel=self.kernel, gamma=self.gamma, class_weight=self.class_weight)
        if self.varies_.sum() >= 2:
            self.ovr_ = OneVsRestClassifier(svm).fit(X, Y[:, self.varies_].astype(int))
        elif self.varies_.any():  # one varying purpose: a plain binary SVM
            self.ovr_ = svm.fit(X, Y[:, self.varies_].ravel())
        else:
            self.ovr_ = None
        return self

    def decision_function(self, images) -> np.ndarray:
        X = self._describe(images)
        X = self.scaler_.transform(X) if self.scaler_ is not None else X
        out = np.tile(self.constant_, (len(X), 1))
        if self.ovr_ is not None:
            out[:, self.varies_] = np.asarray(self.ovr_.decision_function(X)).reshape(len(X), -1)
        return out

    def predict_outputs(self, images) -> dict:
        return {"purposes": 1.0 / (1.0 + np.exp(-self.decision_function(images)))}

    def predict(self, images) -> np.ndarray:
        return self.decision_function(images) > 0


def _digest(image: np.ndarray) -> str:
    return hashlib.sha1(np.ascontiguousarray(image).tobytes() + str(image.shape).encode()).hexdigest()


class GraspGLM(BaseEstimator):
    outputs = ("grasp_maps",)

    def __init__(self, features: dict | None = None, C: float = 1.0, match_weight: float = 1.0,
                 other_weight: float = 0.25, threshold: float = 0.5, min_fraction: float = 0.5,
                 max_iter: int = 300):
        self.features = features
        self.C = C
        self.match_weight = match_weight
        self.other_weight = other_weight
        self.threshold = threshold
        self.min_fraction = min_fraction
        self.max_iter = max_iter

    @property
    def bank(self) -> CellFeatures:
        f = dict(self.features or {})
        if "scales" in f:
            f["scales"] = tuple(f["scales"])
        return CellFeatures(**f)

    def cell_features(self, images) -> np.ndarray:
        cache = getattr(self, "_fit_cache", {})
        keys = [_digest(im) for im in images]
        todo = [i for i, k in enumerate(keys) if k not in cache]
        fresh = dict(zip(todo, self.bank.batch([rgb_of(images[i]) for i in todo]))) if todo else {}
        return np.stack([fresh[i] if i in fresh else cache[k] for i, k in enumerate(keys)])

    def __getstate__(self):
        state = super().__getstate__()
        state.pop("_fit_cache", None)  # the training images' features: not part of the model
        return state

    def fit(self, images, targets):
        bank = self.bank
        self._fit_cache = {}
        F = self.cell_features(images)  # (N, R, C, D)
        # Kept for this object's life (not exported): predicting the training images again, as
        # the threshold chosen on training images does, reuses their features.
        self._fit_cache = {_digest(im): f for im, f in zip(images, F)}
        n, rows, cols, dim = F.shape
        flat = F.reshape(n, rows * cols, dim)
        self.scaler_ = StandardScaler().fit(flat.reshape(-1, dim))
        own = [{p: cell_labels(m, bank.grid_cols, bank.grid_rows, self.min_fraction).ravel()
                for p, m in t["grasp_maps"].items() if m is not None} for t in targets]
        self.models_ = []
        for p in PURPOSES:
            X, y, w = [], [], []
            # A purpose no training image has learns from every object's own grasp region.
            other_weight = self.other_weight if any(p in labels for labels in own) else 1.0
            for i, labels in enumerate(own):
                if p in labels:
                    X.append(flat[i]), y.append(labels[p]), w.append(np.full(rows * cols, self.match_weight))
                elif labels and other_weight > 0:
                    # another purpose's object: its own grasp region (any one) as the label
                    other = next(iter(labels.values()))
                    X.append(flat[i]), y.append(other), w.append(np.full(rows * cols, other_weight))
            if not X or len(np.unique(np.concatenate(y))) < 2:
                raise GraspkitError(f"grasp_glm: no training image has a grasp region for '{p}' or any other purpose")
            glm = LogisticRegression(C=self.C, max_iter=self.max_iter)
            glm.fit(self.scaler_.transform(np.concatenate(X)), np.concatenate(y), sample_weight=np.concatenate(w))
            self.models_.append(glm)
        return self

    def predict_outputs(self, images) -> dict:
        F = self.cell_features(images)
        n, rows, cols, dim = F.shape
        X = self.scaler_.transform(F.reshape(-1, dim))
        maps = np.stack([m.predict_proba(X)[:, 1].reshape(n, rows, cols) for m in self.models_], axis=1)
        return {"grasp_maps": maps}
