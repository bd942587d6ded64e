"""Scikit-learn estimator API over a LightningModule, so neural and classical models run
through one evaluation protocol (the same splits, the same metric code).

`fit(X, y)` hands the fold to the datamodule (vocabulary, tensors, loaders), completes the
partially-instantiated module with what the fold provides (e.g. the embedding matrix), and
trains it with a fresh Trainer. `predict_proba` runs the trained module on encoded inputs.
"""

from __future__ import annotations

from contextlib import contextmanager
from pathlib import Path
from typing import Callable

import lightning as L
import numpy as np

from graspkit.resume import last_checkpoint


VARIANTS = ("int8", "no_tta")  # evaluate_variants: how a fitted net can also predict


class LightningEstimator:
    def __init__(self, module_factory: Callable[..., L.LightningModule], datamodule,
                 trainer_factory: Callable[..., L.Trainer], seed: int = 0, resume: bool = False,
                 final_checkpoint_dir: Path | None = None):
        self.module_factory = module_factory
        self.datamodule = datamodule
        self.trainer_factory = trainer_factory
        self.seed = seed
        self.resume = resume
        self.final_checkpoint_dir = final_checkpoint_dir
        # Set by the protocol runner: a split's fit writes last.ckpt here every epoch, and its
        # training curve (metrics.csv) into curve_dir.
        self.checkpoint_dir: Path | None = None
        self.curve_dir: Path | None = None

    def fit(self, X, y, extra_X=(), quiet: bool = True):
        L.seed_everything(self.seed, workers=True, verbose=False)
        self.datamodule.set_fold(X, y, extra_inputs=extra_X)
        self.fit_inputs_ = X  # INT8 calibration samples these (int8, export.quantize)
        self.classes_ = np.arange(len(self.datamodule.label_names))
        self.module_ = self.module_factory(**self.datamodule.model_kwargs())
        folder = self.checkpoint_dir if quiet else self.final_checkpoint_dir
        self.trainer_ = self.trainer_factory(quiet=quiet, checkpoint_dir=folder if quiet else None,
                                             curve_dir=self.curve_dir if quiet else None)
        ckpt = last_checkpoint(folder) if self.resume else None
        self.trainer_.fit(self.module_, datamodule=self.datamodule, ckpt_path=ckpt, weights_only=True)
        return self

    def predict_proba(self, X) -> np.ndarray:
        ids = self.datamodule.encode(X)
        scores = self.module_.predict_scores(ids).cpu().numpy().astype(np.float64)
        return scores / np.clip(scores.sum(axis=1, keepdims=True), 1e-12, None)

    def predict(self, X) -> np.ndarray:
        return self.classes_[np.argmax(self.predict_proba(X), axis=1)]

    def calibration(self, train_inputs=None) -> np.ndarray:
        """Encoded INT8 calibration inputs: a seeded sample of the training inputs."""
        from graspkit.quantize import calibration_sample

        inputs = self.fit_inputs_ if train_inputs is None else train_inputs
        x = self.datamodule.encode(calibration_sample(inputs, self.seed))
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
