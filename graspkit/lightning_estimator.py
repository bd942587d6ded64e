"""Scikit-learn estimator API over a LightningModule, so neural and classical models run
through one evaluation protocol (the same splits, the same metric code).

`fit(X, y)` builds the fold's training set in a copy of the datamodule (the constructor's
datamodule is a template that no fit changes: one estimator per split, `clone` shares it),
completes the partially-instantiated module with what the fold provides (e.g. the embedding
matrix), and trains it with a fresh Trainer. `predict_proba` / `predict_outputs` run the trained
module on inputs the fold's datamodule encodes; `export` writes its ONNX artifact.
"""

from __future__ import annotations

import copy
from contextlib import contextmanager
from pathlib import Path
from typing import Callable

import lightning as L
import numpy as np
from sklearn.base import BaseEstimator

from graspkit.resume import last_checkpoint


VARIANTS = ("int8", "no_tta")  # evaluate_variants: how a fitted net can also predict


class LightningEstimator(BaseEstimator):
    """`final`: the exported fit (the configured callbacks and loggers; with `resume` it continues
    from `checkpoint_dir`'s last.ckpt). Otherwise a protocol split's fit: no bars or configured
    loggers; `checkpoint_dir` gets its last.ckpt (resume), `curve_dir` its training curve."""

    def __init__(self, module_factory: Callable[..., L.LightningModule], datamodule,
                 trainer_factory: Callable[..., L.Trainer], seed: int = 0, resume: bool = False,
                 final: bool = False, checkpoint_dir: Path | None = None, curve_dir: Path | None = None):
        self.module_factory = module_factory
        self.datamodule = datamodule
        self.trainer_factory = trainer_factory
        self.seed = seed
        self.resume = resume
        self.final = final
        self.checkpoint_dir = checkpoint_dir
        self.curve_dir = curve_dir

    def __sklearn_clone__(self):
        # The default clone deep-copies every parameter: here the datamodule, with its dataset.
        # fit never changes the template datamodule, so a clone shares it.
        return type(self)(**self.get_params(deep=False))

    def fit(self, X, y, extra_X=()):
        L.seed_everything(self.seed, workers=True, verbose=False)
        self.datamodule_ = copy.copy(self.datamodule)  # the fold's training set lives in the copy
        self.datamodule_.set_fold(X, y, extra_inputs=extra_X)
        self.fit_inputs_ = X  # INT8 calibration samples these (int8, export.quantize)
        self.classes_ = np.arange(len(self.datamodule_.label_names))
        self.module_ = self.module_factory(**self.datamodule_.model_kwargs())
        self.trainer_ = self.trainer_factory(final=self.final, checkpoint_dir=self.checkpoint_dir,
                                             curve_dir=self.curve_dir)
        ckpt = last_checkpoint(self.checkpoint_dir) if self.resume else None
        self.trainer_.fit(self.module_, datamodule=self.datamodule_, ckpt_path=ckpt, weights_only=True)
        return self

    def encode(self, X):
        return self.datamodule_.encode(X)

    def predict_proba(self, X) -> np.ndarray:
        scores = self.module_.predict_scores(self.encode(X)).cpu().numpy().astype(np.float64)
        return scores / np.clip(scores.sum(axis=1, keepdims=True), 1e-12, None)

    def predict(self, X) -> np.ndarray:
        return self.classes_[np.argmax(self.predict_proba(X), axis=1)]

    @property
    def outputs(self) -> tuple[str, ...]:
        """The net's named outputs (purpose: purposes, grasp maps, regions); a classifier's: probabilities."""
        return tuple(getattr(self.module_, "outputs", ("probabilities",)))

    def predict_outputs(self, X) -> dict:
        if not hasattr(self.module_, "predict_outputs"):  # a classifier
            return {"probabilities": self.predict_proba(X)}
        return self.module_.predict_outputs(self.encode(X))

    def export(self, folder: Path, example, input_name: str, output_names, quantize: str | None = None) -> dict:
        """The fitted net's ONNX artifact in `folder` (static INT8 beside fp32 with quantize='int8',
        calibrated on the fit's inputs), its preprocessing (the datamodule's `export_metadata`) and
        its last checkpoint; returns the model.json entries. `example`: raw inputs, every axis 0 is batch."""
        from graspkit.onnx_io import ONNX_FILE, save_onnx

        outputs = [output_names] if isinstance(output_names, str) else list(output_names)
        extra = dict(getattr(self.module_, "dynamic_axes", None) or {})  # e.g. a point cloud's points axis
        axes = {name: {0: "batch", **extra} for name in [input_name, *outputs]}
        meta = {"artifact": save_onnx(self.module_.inference_module(), self.encode(example), folder, input_name,
                                      output_names, axes), "format": "onnx"}
        if quantize:
            from graspkit.export import INT8_FILE
            from graspkit.quantize import quantize_onnx

            meta.update(artifact=INT8_FILE, fp32_artifact=ONNX_FILE,
                        quantization=quantize_onnx(folder / ONNX_FILE, folder / INT8_FILE, self.calibration()))
        describe = getattr(self.datamodule_, "export_metadata", None)
        if describe is not None:
            meta.update(describe(folder))
        ckpt = self.trainer_.checkpoint_callback
        if ckpt is not None and ckpt.last_model_path:
            meta["checkpoint"] = str(Path(ckpt.last_model_path).resolve())
        return meta

    def calibration(self, train_inputs=None) -> np.ndarray:
        """Encoded INT8 calibration inputs: a seeded sample of the training inputs."""
        from graspkit.quantize import calibration_sample

        inputs = self.fit_inputs_ if train_inputs is None else train_inputs
        x = self.encode(calibration_sample(inputs, self.seed))
        return x.numpy() if hasattr(x, "numpy") else np.asarray(x)

    @contextmanager
    def variant(self, name: str, train_inputs=None):
        """Within: the fitted net predicts as `name`: int8 (its static INT8 model) or no_tta
        (without test-time augmentation: a net without any predicts as it always does)."""
        if name == "int8":
            with self.int8(train_inputs):
                yield self
        elif name == "no_tta":
            hp = self.module_.hparams
            keys = [k for k in hp if k.startswith("tta")]
            before = {k: hp[k] for k in keys}
            try:
                for k in keys:
                    hp[k] = False
                yield self
            finally:
                hp.update(before)
        else:
            raise ValueError(f"unknown variant {name!r}")

    @contextmanager
    def int8(self, train_inputs=None):
        """Within: the fitted net's predictions run through its ONNX Runtime static INT8 model,
        calibrated on a seeded sample of `train_inputs` (default: the fit's; graspkit.quantize)."""
        import tempfile

        from graspkit.quantize import int8_module

        calibration = self.calibration(train_inputs)
        with tempfile.TemporaryDirectory(prefix="graspkit-split-int8-") as tmp:
            quantized = int8_module(self.module_.inference_module(), calibration, Path(tmp))
            self.module_.inference_module = lambda: quantized
            try:
                yield self
            finally:
                del self.module_.inference_module  # the class's own method again
