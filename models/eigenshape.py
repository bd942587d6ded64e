"""Eigenshapes (cognitive-grasp paper, Sec. 5): PCA on projected depth images of the object's
cloud, classified on the PCA coefficients by

- `euclid`: weighted Euclidean nearest neighbour. The paper weighs the distance "according to
  the dimension of the coefficients"; we weigh dimension d by 1 / lambda_d (the eigenvalue, so
  every eigenshape counts alike, `weights: inverse_eigenvalue`), by lambda_d / sum(lambda)
  (`eigenvalue`: dominant shapes count more) or uniformly (`uniform`).
- `mlp`: a multi-layer perceptron (scikit-learn MLPClassifier);
- `svm`: an RBF SVM on standardised coefficients.

Scores: a softmax over negative class distances (euclid) or decision values (svm), the MLP's
probabilities. Inputs: point clouds in the table frame (perception/projection.py).
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.decomposition import PCA
from sklearn.neural_network import MLPClassifier
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC

from perception.errors import GraspkitError
from scipy.special import softmax  # row-wise: a ranking of classes, not a calibrated probability
from perception.projection import ProjectionConfig, project


class EigenshapeClassifier(ClassifierMixin, BaseEstimator):
    def __init__(self, projection: dict | None = None, n_components: int = 20, classifier: str = "euclid",
                 weights: str = "inverse_eigenvalue", hidden: tuple = (64,), C: float = 10.0, seed: int = 0):
        self.projection = projection
        self.n_components = n_components
        self.classifier = classifier
        self.weights = weights
        self.hidden = hidden
        self.C = C
        self.seed = seed

    def images(self, clouds) -> np.ndarray:
        cfg = ProjectionConfig(**(self.projection or {}))
        return np.stack([project(np.asarray(c), cfg).ravel() for c in clouds])

    def fit(self, clouds, y):
        X = self.images(clouds)
        y = np.asarray(y)
        k = min(self.n_components, len(X) - 1, X.shape[1])
        self.pca_ = PCA(k, random_state=self.seed).fit(X)
        Z = self.pca_.transform(X)
        self.classes_ = np.unique(y)
        lam = self.pca_.explained_variance_
        if self.classifier == "euclid":
            self.w_ = {"inverse_eigenvalue": 1 / np.maximum(lam, 1e-12), "eigenvalue": lam / lam.sum(),
                       "uniform": np.ones_like(lam)}.get(self.weights)
            if self.w_ is None:
                raise GraspkitError(f"unknown eigenshape weights '{self.weights}'")
            self.train_z_, self.train_y_ = Z, y
        elif self.classifier == "mlp":
            self.model_ = MLPClassifier(tuple(self.hidden), max_iter=2000, random_state=self.seed).fit(Z, y)
        elif self.classifier == "svm":
            self.scaler_ = StandardScaler().fit(Z)
            self.model_ = SVC(C=self.C, gamma="scale", decision_function_shape="ovr").fit(self.scaler_.transform(Z), y)
        else:
            raise GraspkitError(f"unknown eigenshape classifier '{self.classifier}' (euclid, mlp or svm)")
        return self

    def predict_proba(self, clouds) -> np.ndarray:
        Z = self.pca_.transform(self.images(clouds))
        if self.classifier == "euclid":
            d = (((Z[:, None, :] - self.train_z_[None]) ** 2) * self.w_).sum(-1)  # (n, train)
            per_class = np.stack([d[:, self.train_y_ == c].min(axis=1) for c in self.classes_], axis=1)
            return softmax(-np.sqrt(per_class), axis=1)
        if self.classifier == "mlp":
            return self.model_.predict_proba(Z)
        s = self.model_.decision_function(self.scaler_.transform(Z))
        return softmax(s if s.ndim == 2 else np.column_stack([-s, s]), axis=1)

    def predict(self, clouds) -> np.ndarray:
        return self.classes_[np.argmax(self.predict_proba(clouds), axis=1)]
