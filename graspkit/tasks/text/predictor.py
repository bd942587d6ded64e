"""Inference on a text export (no training code paths or data needed): raw text or an object
name (described from WordNet) -> grasp type with probabilities."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from graspkit import export as ex
from graspkit.errors import GraspkitError
from graspkit.results import probability_lines


class TextPredictor:
    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.meta = ex.read_meta(self.folder)
        ex.check_task(self.meta, self.folder, "text")
        self.label_names = list(self.meta["label_names"])
        fmt = self.meta.get("format")
        if fmt == "arrays":  # plain NumPy: no scikit-learn, SciPy or NLTK package import (a cold start)
            from models.linear_text import TfidfSVMArrays

            self.arrays = TfidfSVMArrays.load(self.folder / self.meta["artifact"])
            self.preprocessor = self.arrays.tokenizer
            self.index = self.arrays.index
            self._predict = self.arrays.predict_proba
            return
        from datamodules.text_preprocessing import TextPreprocessor

        self.preprocessor = TextPreprocessor(**self.meta.get("preprocessing", {}))
        if fmt == "skops":
            self.estimator = ex.load_estimator(self.folder, self.meta["artifact"], "text")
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
        from datamodules.preprocessing import encode_tokens

        ids = encode_tokens([self.preprocessor.tokens(t) for t in texts], self.index, self.max_len)
        scores = self.session.run(None, {self.session.get_inputs()[0].name: ids})[0].astype(np.float64)
        return scores / np.clip(scores.sum(axis=1, keepdims=True), 1e-12, None)

    def raw_outputs(self, inputs) -> dict:
        """The model's raw outputs for dataset inputs (texts): the contract test's parity check."""
        return {"probabilities": self._predict(list(inputs))}

    def check(self, text: str) -> str:
        if not isinstance(text, str) or not text.strip():
            raise GraspkitError("empty text: give a description of the object")
        if not self.preprocessor.tokens(text):
            raise GraspkitError("the text has no content words after preprocessing (only stopwords or symbols)")
        if not self.known_tokens(text):
            raise GraspkitError(f"none of the words in {text[:60]!r} are known to this model")
        return text

    def _result(self, proba: np.ndarray) -> dict:
        best = int(np.argmax(proba))
        return {
            "grasp": self.label_names[best],
            "probabilities": {n: round(float(p), 6) for n, p in zip(self.label_names, proba)},
            "model": self.meta.get("model"),
        }

    def predict(self, text: str) -> dict:
        return self._result(self._predict([self.check(text)])[0])

    def predict_texts(self, texts: list[str]) -> list[dict]:
        """Many descriptions in one model call (each checked first)."""
        return [self._result(p) for p in self._predict([self.check(t) for t in texts])]

    def predict_object(self, name: str, sense: str | None = None) -> dict:
        """An object name (optionally with a hint, "iron (for clothes)", or an explicit WordNet
        sense, "iron.n.04") -> the sense a person means -> its description -> the grasp."""
        from graspkit.object_lookup import lookup_object

        found = lookup_object(name, sense)
        return {"object": name, "synset": found.synset, "lexname": found.lexname, "gloss": found.gloss,
                "sense_score": found.score, "alternatives": found.alternatives, **self.predict(found.text)}

    # ------------------------------------------------------------------ the Predictor contract
    def predict_input(self, kind: str, value: str, options: dict | None = None) -> dict:
        if kind == "text":
            return self.predict(value)
        if kind == "object":
            return self.predict_object(value, (options or {}).get("sense"))
        raise GraspkitError(f"a text export takes --text or --object, not --{kind}")

    def predict_batch(self, kind: str, values: list[str], options: dict | None = None) -> list[dict]:
        if kind == "text":
            return self.predict_texts(values)
        return [self.predict_input(kind, v, options) for v in values]

    @staticmethod
    def describe(result: dict) -> str:
        lines = []
        if "synset" in result:
            lines.append(f"sense: {result['synset']} ({result['lexname']}, score {result['sense_score']:.2f}): "
                         f"{result['gloss']}")
            lines += [f"  or {a['synset']} ({a['score']:.2f}): {a['gloss'][:70]}" for a in result["alternatives"][:3]]
        lines.append(f"grasp: {result['grasp']}")
        return "\n".join(lines + probability_lines(result["probabilities"]))

    def save(self, result, out: Path, stem: str) -> list[Path]:
        return []  # nothing to draw for a text result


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


Predictor = TextPredictor
