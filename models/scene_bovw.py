"""Bag of visual words (paper Sec. II-C; MATLAB bagOfFeatures + trainImageCategoryClassifier):
local descriptors -> k-means vocabulary -> normalised word histograms -> linear SVM.

Descriptors: SIFT (OpenCV) on a dense grid, as MATLAB's bagOfFeatures samples SURF on a grid,
or at detected keypoints (`detector: keypoints`); ORB as an option (`descriptor: orb`, binary
descriptors clustered as floats). MATLAB keeps the strongest 80% of features per class for the
vocabulary; we subsample at random (`max_vocab_descriptors`). Scores: a softmax over the SVM's
decision values (LinearSVC has no probabilities; documented, monotone in the SVM margin).
"""

from __future__ import annotations

import cv2
import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.cluster import MiniBatchKMeans
from sklearn.svm import LinearSVC

from perception.errors import GraspkitError
from scipy.special import softmax  # row-wise: a ranking of classes, not a calibrated probability
from perception.image_io import shrink_to


def to_gray(image: np.ndarray, max_side: int) -> np.ndarray:
    return shrink_to(cv2.cvtColor(image, cv2.COLOR_RGB2GRAY) if image.ndim == 3 else image, max_side)


def describe(gray: np.ndarray, descriptor: str = "sift", detector: str = "dense", step: int = 8,
             size: float = 16.0) -> np.ndarray:
    """Local descriptors of one grayscale image, (n, d) float32 (n may be 0)."""
    if descriptor == "sift":
        extractor = cv2.SIFT_create()
    elif descriptor == "orb":
        extractor = cv2.ORB_create(nfeatures=1000, edgeThreshold=15, patchSize=15)
    else:
        raise GraspkitError(f"unknown descriptor '{descriptor}' (sift or orb)")
    if detector == "dense":
        h, w = gray.shape
        half = int(size // 2)
        keypoints = [cv2.KeyPoint(float(x), float(y), size) for y in range(half, h - half + 1, step)
                     for x in range(half, w - half + 1, step)]
        keypoints, desc = extractor.compute(gray, keypoints)
    elif detector == "keypoints":
        keypoints, desc = extractor.detectAndCompute(gray, None)
    else:
        raise GraspkitError(f"unknown detector '{detector}' (dense or keypoints)")
    if desc is None:
        return np.zeros((0, 128 if descriptor == "sift" else 32), np.float32)
    if descriptor == "orb":  # 32 bytes -> 256 bits, so k-means sees Hamming-like geometry
        desc = np.unpackbits(desc, axis=1)
    return desc.astype(np.float32)


class _DescriptorMemo:
    """Descriptors of the images a fit has seen, by content, within this process: the protocol's
    repeated splits and the final fit describe each training image once (describing is most of a
    BoVW fit). Only `fit` adds entries, so a served model's memory does not grow; oldest out
    first beyond `max_bytes`."""

    def __init__(self, max_bytes: int = 256 * 2**20):
        from collections import OrderedDict

        self.max_bytes, self.bytes, self.items = max_bytes, 0, OrderedDict()

    @staticmethod
    def key(image: np.ndarray, settings: tuple) -> tuple:
        import hashlib

        digest = hashlib.blake2b(np.ascontiguousarray(image).data, digest_size=16).hexdigest()
        return digest, image.shape, str(image.dtype), settings

    def get(self, key):
        return self.items.get(key)

    def put(self, key, desc: np.ndarray) -> None:
        if key in self.items:
            return
        self.items[key] = desc
        self.bytes += desc.nbytes
        while self.bytes > self.max_bytes and self.items:
            self.bytes -= self.items.popitem(last=False)[1].nbytes


_MEMO = _DescriptorMemo()


class BoVWClassifier(ClassifierMixin, BaseEstimator):
    def __init__(self, vocabulary_size: int = 500, descriptor: str = "sift", detector: str = "dense",
                 step: int = 8, patch_size: float = 16.0, max_side: int = 256, C: float = 1.0,
                 max_vocab_descriptors: int = 100_000, seed: int = 0):
        self.vocabulary_size = vocabulary_size
        self.descriptor = descriptor
        self.detector = detector
        self.step = step
        self.patch_size = patch_size
        self.max_side = max_side
        self.C = C
        self.max_vocab_descriptors = max_vocab_descriptors
        self.seed = seed

    def _descriptors(self, images, remember: bool = False) -> list[np.ndarray]:
        settings = (self.max_side, self.descriptor, self.detector, self.step, self.patch_size)
        out = []
        for im in images:
            key = _MEMO.key(np.asarray(im), settings)
            desc = _MEMO.get(key)
            if desc is None:
                desc = describe(to_gray(im, self.max_side), self.descriptor, self.detector, self.step, self.patch_size)
                if remember:
                    _MEMO.put(key, desc)
            out.append(desc)
        return out

    def _histograms(self, descs: list[np.ndarray]) -> np.ndarray:
        k = self.kmeans_.n_clusters
        out = np.zeros((len(descs), k))
        for i, d in enumerate(descs):
            if len(d):
                out[i] = np.bincount(self.kmeans_.predict(d), minlength=k)
        # L2-normalised word frequencies (MATLAB's bagOfFeatures encode default)
        norms = np.linalg.norm(out, axis=1, keepdims=True)
        return out / np.where(norms > 0, norms, 1.0)

    def fit(self, images, y):
        descs = self._descriptors(images, remember=True)
        pool = np.concatenate([d for d in descs if len(d)]) if any(len(d) for d in descs) else None
        if pool is None or len(pool) < self.vocabulary_size:
            raise GraspkitError(f"only {0 if pool is None else len(pool)} descriptors for a vocabulary of {self.vocabulary_size} words")
        rng = np.random.default_rng(self.seed)
        if len(pool) > self.max_vocab_descriptors:
            pool = pool[rng.choice(len(pool), self.max_vocab_descriptors, replace=False)]
        self.kmeans_ = MiniBatchKMeans(self.vocabulary_size, random_state=self.seed, batch_size=4096,
                                       n_init=3, max_iter=100).fit(pool)
        self.svm_ = LinearSVC(C=self.C, random_state=self.seed).fit(self._histograms(descs), y)
        self.classes_ = self.svm_.classes_
        return self

    def decision_function(self, images) -> np.ndarray:
        scores = self.svm_.decision_function(self._histograms(self._descriptors(images)))
        return scores if scores.ndim == 2 else np.column_stack([-scores, scores])

    def predict_proba(self, images) -> np.ndarray:
        return softmax(self.decision_function(images), axis=1)

    def predict(self, images) -> np.ndarray:
        return self.classes_[np.argmax(self.decision_function(images), axis=1)]
