"""Inference on a text export (no training code paths or data needed): raw text -> grasp."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from datamodules.text_preprocessing import TextPreprocessor
from graspkit import export as ex
from graspkit.errors import GraspkitError


class TextPredictor:
    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.meta = ex.read_meta(self.folder)
        if self.meta["task"] != "text":
            raise GraspkitError(f"{folder} is a '{self.meta['task']}' export, not a text -> grasp export")
        self.label_names = list(self.meta["label_names"])
        self.preprocessor = TextPreprocessor(**self.meta.get("preprocessing", {}))
        fmt = self.meta.get("format")
        if fmt == "skops":
            self.estimator = ex.load_estimator(self.folder, self.meta["artifact"])
            self._predict = self._predict_estimator
        elif fmt == "onnx":
            self.session = ex.onnx_session(self.folder, self.meta["artifact"])
            vocab_file = self.folder / self.meta.get("vocabulary", "vocab.json")
            try:
                vocab = json.loads(vocab_file.read_text())
            except (OSError, json.JSONDecodeError, UnicodeDecodeError):
                raise GraspkitError(f"{vocab_file} is missing or corrupt") from None
            self.index = {t: i for i, t in enumerate(vocab)}
            self.max_len = int(self.meta["max_len"])
            self._predict = self._predict_onnx
        else:
            raise GraspkitError(f"{folder}: unknown export format {fmt!r}")

    def known_tokens(self, text: str) -> list[str]:
        tokens = self.preprocessor.tokens(text)
        if hasattr(self, "index"):
            return [t for t in tokens if t in self.index]
        vocab = _estimator_vocabulary(self.estimator)
        return [t for t in tokens if vocab is None or t in vocab]

    def _predict_estimator(self, texts: list[str]) -> np.ndarray:
        return np.asarray(self.estimator.predict_proba(texts), dtype=np.float64)

    def _predict_onnx(self, texts: list[str]) -> np.ndarray:
        ids = np.zeros((len(texts), self.max_len), dtype=np.int64)
        for i, text in enumerate(texts):
            row = [self.index.get(t, 1) for t in self.preprocessor.tokens(text)][: self.max_len]
            ids[i, : len(row)] = row
        scores = self.session.run(None, {self.session.get_inputs()[0].name: ids})[0].astype(np.float64)
        return scores / np.clip(scores.sum(axis=1, keepdims=True), 1e-12, None)

    def predict(self, text: str) -> dict:
        if not isinstance(text, str) or not text.strip():
            raise GraspkitError("empty text: give a description of the object")
        if not self.preprocessor.tokens(text):
            raise GraspkitError("the text has no content words after preprocessing (only stopwords or symbols)")
        if not self.known_tokens(text):
            raise GraspkitError(f"none of the words in {text[:60]!r} are known to this model")
        proba = self._predict([text])[0]
        best = int(np.argmax(proba))
        return {
            "grasp": self.label_names[best],
            "probabilities": {n: round(float(p), 6) for n, p in zip(self.label_names, proba)},
            "model": self.meta.get("model"),
        }


def _estimator_vocabulary(estimator):
    """Token vocabulary of a fitted text pipeline (tf-idf/count vocabulary or BM25 documents)."""
    pipeline = getattr(estimator, "pipeline_", None)
    vocab = set()
    stack = [pipeline]
    while stack:
        node = stack.pop()
        if node is None:
            continue
        if hasattr(node, "vocabulary_"):
            vocab |= set(node.vocabulary_)
        if hasattr(node, "bm25_"):
            vocab |= set(node.bm25_.idf)
        for attr in ("steps", "transformer_list"):
            stack.extend(step for _, step in getattr(node, attr, []) if hasattr(step, "__dict__"))
    return vocab or None
