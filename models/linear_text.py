"""A fitted tf-idf + linear SVM (models.text_classical.TfidfSVMText) as plain NumPy arrays, for a
text export that predicts without scikit-learn or SciPy (a cold prediction in well under 1 s,
against about 3 s of imports through skops): the vocabulary, idf weights and the SVM's pairwise
(one-vs-one) weights in model.npz, with the preprocessing's stop words and settings. Written by
TfidfSVMText.to_arrays and checked there against the fitted pipeline, so both give one answer."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np

from datamodules.text_tokens import Tokenizer
from perception.errors import GraspkitError

ARRAYS_FILE = "model.npz"


class TfidfSVMArrays:
    def __init__(self, vocabulary, idf, coef, intercept, classes, stop_words, preprocessing: dict):
        self.vocabulary = [str(t) for t in vocabulary]
        self.index = {t: i for i, t in enumerate(self.vocabulary)}
        self.idf = np.asarray(idf, dtype=np.float64)
        self.coef = np.asarray(coef, dtype=np.float64)  # (pairs, vocabulary): class i vs j, i < j, in order
        self.intercept = np.asarray(intercept, dtype=np.float64)
        self.classes = np.asarray(classes)
        self.stop_words = sorted(stop_words)
        self.preprocessing = dict(preprocessing)
        self.tokenizer = Tokenizer(self.stop_words, **self.preprocessing)
        k = len(self.classes)
        if self.coef.shape != (k * (k - 1) // 2, len(self.vocabulary)) or self.idf.shape != (len(self.vocabulary),):
            raise GraspkitError(f"inconsistent tf-idf SVM arrays: coef {self.coef.shape}, idf {self.idf.shape}, "
                                f"{k} classes, {len(self.vocabulary)} words")

    # ------------------------------------------------------------------ files
    def save(self, path: Path) -> None:
        np.savez(path, vocabulary=np.array(self.vocabulary), idf=self.idf, coef=self.coef, intercept=self.intercept,
                 classes=self.classes, stop_words=np.array(self.stop_words),
                 preprocessing=np.array(json.dumps(self.preprocessing)))

    @classmethod
    def load(cls, path: Path) -> "TfidfSVMArrays":
        try:
            with np.load(path, allow_pickle=False) as z:
                return cls(z["vocabulary"], z["idf"], z["coef"], z["intercept"], z["classes"], z["stop_words"],
                           json.loads(str(z["preprocessing"])))
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, json.JSONDecodeError) as exc:
            raise GraspkitError(f"{path} is not a readable tf-idf SVM export ({type(exc).__name__})") from None

    # ------------------------------------------------------------------ the model
    def features(self, texts) -> np.ndarray:
        """TfidfVectorizer's defaults: raw counts x idf, each row scaled to unit length."""
        x = np.zeros((len(texts), len(self.vocabulary)))
        for row, text in enumerate(texts):
            for token in self.tokenizer.tokens(text):
                col = self.index.get(token)
                if col is not None:
                    x[row, col] += 1.0
        x *= self.idf
        norms = np.linalg.norm(x, axis=1, keepdims=True)
        return x / np.where(norms > 0, norms, 1.0)

    def decision_scores(self, texts) -> np.ndarray:
        """SVC(decision_function_shape='ovr') scores: the pairwise votes plus their confidences
        squashed into (-1/3, 1/3), scikit-learn's rule for turning one-vs-one into per-class scores
        (written out here: the export's scores must equal the fitted model's)."""
        pairwise = self.features(texts) @ self.coef.T + self.intercept
        k = len(self.classes)
        votes, confidence = np.zeros((len(pairwise), k)), np.zeros((len(pairwise), k))
        pair = 0
        for i in range(k):
            for j in range(i + 1, k):
                d = pairwise[:, pair]
                confidence[:, i] += d
                confidence[:, j] -= d
                votes[:, i] += d >= 0
                votes[:, j] += d < 0
                pair += 1
        return votes + confidence / (3 * (np.abs(confidence) + 1))

    def predict_proba(self, texts) -> np.ndarray:
        """A softmax over the scores, as TfidfSVMText.predict_proba: a ranking, not a calibrated probability."""
        s = self.decision_scores(texts)
        e = np.exp(s - s.max(axis=1, keepdims=True))
        return e / e.sum(axis=1, keepdims=True)
