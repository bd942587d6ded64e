"""Turns a model config into estimator factories: one code path for scikit-learn-style
estimators and LightningModules (behind LightningEstimator)."""

from __future__ import annotations

import dataclasses
import logging
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import lightning as L
from hydra.utils import instantiate
from lightning.pytorch.callbacks import ModelCheckpoint
from omegaconf import DictConfig, OmegaConf

from graspkit.errors import GraspkitError
from graspkit.resume import ProtocolState, RngState, global_rank
from graspkit.lightning_estimator import VARIANTS, LightningEstimator


def quiet_lightning() -> None:
    """Lightning's per-fit banners (GPU available, tips, max_epochs reached) drown the CV bar."""
    for name in ("lightning", "lightning.pytorch", "lightning.fabric", "pytorch_lightning"):
        logging.getLogger(name).setLevel(logging.ERROR)
    warnings.filterwarnings("ignore", message=".*does not have many workers.*")
    warnings.filterwarnings("ignore", message=".*litlogger.*")
    warnings.filterwarnings("ignore", message=".*GPU available but not used.*")
    warnings.filterwarnings("ignore", message=".*Total length of .* across ranks is zero.*")  # no val split
    warnings.filterwarnings("ignore", message=".*isinstance\\(treespec, LeafSpec\\)` is deprecated.*")  # Lightning vs torch
    warnings.filterwarnings("ignore", message=".*Checkpoint directory .* exists and is not empty.*")  # resume, export.py


@dataclass
class ModelSpec:
    """A model config's estimators: `make(k)` a fresh one for protocol split k, `final()` the one
    whose fit is exported, and `export` its artifact. The two kinds (EstimatorSpec, NetSpec) are
    the only place that tells scikit-learn models and LightningModules apart."""

    name: str
    make: Callable[[int], object]  # split index -> fresh estimator
    state_dir: Path | None = None  # where finished splits are kept (resume); None = not kept
    resume: bool = False
    writer: bool = True  # False on DDP ranks > 0: they read the state, rank 0 writes it
    variants: tuple = ()  # evaluate_variants: each split's net also predicts as each of these
    suffix: str = ""  # ".int8": that variant's predictions' states (ModelSpec.variant_predictions)
    is_net = False  # a LightningModule: the datamodule builds its training set; ONNX export
    transductive = False  # its fit also sees the test inputs (never their labels): embedding look-ups

    states: list = dataclasses.field(default_factory=list)  # the protocol states handed out (their resumed time)

    def protocol_state(self, key: str = "cv") -> ProtocolState | None:
        if self.state_dir is None:
            return None
        state = ProtocolState(self.state_dir / f"{key}{self.suffix}", self.resume, self.writer, variants=self.variants)
        self.states.append(state)
        return state

    def variant_predictions(self, variant: str) -> "ModelSpec":
        """The same model whose protocol reads back its splits' predictions as `variant` (nothing is trained)."""
        def refuse(k):
            raise GraspkitError(f"split {k} has no {variant} predictions in {self.state_dir}; rerun without resume=true")
        return dataclasses.replace(self, make=refuse, resume=True, variants=(), suffix=f".{variant}")

    def final(self, attempt: int = 0):
        """A fresh estimator for the exported fit (`attempt` > 0: a reseeded retry)."""
        raise NotImplementedError

    def export(self, est, folder: Path, example, input_name: str, output_names, quantize: str | None) -> dict:
        """Write the fitted `est`'s artifact into `folder`; its model.json entries."""
        raise NotImplementedError

    def check_export(self, quantize: str | None) -> None:
        """Refuse export settings this kind cannot honour (before hours of protocol)."""

    def discard(self, est) -> None:
        """Remove what a rejected final fit left behind (fit_and_export refits with a new seed)."""

    def check_reexport(self) -> None:
        """What export.py needs of a finished run beyond its config."""


@dataclass
class EstimatorSpec(ModelSpec):
    """A scikit-learn-style estimator: refit for the export (the fits are deterministic), saved with skops."""

    final_make: Callable[[], object] | None = None

    def final(self, attempt: int = 0):
        return self.final_make()

    def export(self, est, folder, example, input_name, output_names, quantize) -> dict:
        """skops; a model that also has a plain-array form (`to_arrays`, checked against itself on
        `example`) serves that, with the skops file beside it for Python users."""
        from graspkit.export import save_estimator

        self.check_export(quantize)
        meta = {"artifact": save_estimator(est, folder), "format": "skops"}
        if callable(getattr(est, "to_arrays", None)):
            from models.linear_text import ARRAYS_FILE

            est.to_arrays(example).save(folder / ARRAYS_FILE)
            meta = {"artifact": ARRAYS_FILE, "format": "arrays", "skops_artifact": meta["artifact"]}
        return meta

    def check_export(self, quantize):
        if quantize:
            raise GraspkitError(f"export.quantize applies to the nets' ONNX exports; '{self.name}' is a scikit-learn model")


@dataclass
class NetSpec(ModelSpec):
    """A LightningModule behind LightningEstimator: exported as ONNX from its final fit."""

    final_make: Callable[[int], object] | None = None  # attempt -> the final fit's estimator
    checkpoint_dir: Path | None = None  # the final fit's checkpoints (export.py re-exports from them)
    is_net = True
    transductive = True

    def final(self, attempt: int = 0):
        return self.final_make(attempt)

    def export(self, est, folder, example, input_name, output_names, quantize) -> dict:
        return est.export(folder, example, input_name, output_names, quantize)

    def discard(self, est) -> None:
        """The rejected fit's checkpoints: export.py and resume=true must find the refit's last.ckpt."""
        ckpt = est.trainer_.checkpoint_callback
        if ckpt is None:
            return
        for path in {*getattr(ckpt, "best_k_models", {}), ckpt.last_model_path, ckpt.best_model_path}:
            if path:
                Path(path).unlink(missing_ok=True)

    def check_reexport(self) -> None:
        from graspkit.resume import last_checkpoint

        if self.checkpoint_dir is None or last_checkpoint(self.checkpoint_dir) is None:
            where = self.checkpoint_dir / "last.ckpt" if self.checkpoint_dir else "callbacks.model_checkpoint.dirpath"
            raise GraspkitError(f"no checkpoint to export: {where} is missing")


def _trainer_factory(cfg: DictConfig) -> Callable[..., L.Trainer]:
    def make(final: bool = False, checkpoint_dir: Path | None = None, curve_dir: Path | None = None) -> L.Trainer:
        """final: the exported fit (the configured callbacks and loggers). Otherwise a protocol
        split (no bars, configured loggers or checkpoints): `checkpoint_dir` then gets the split's
        own last.ckpt every `split_checkpoint_every` epochs (resume), `curve_dir` its training
        curve (metrics.csv: loss and training metrics per epoch)."""
        quiet = not final
        callbacks = []
        for name, cb in (cfg.get("callbacks") or {}).items():
            if cb is None or "_target_" not in cb:
                continue
            if quiet and name != "early_stopping":  # folds: no checkpoints or progress bars
                continue
            callbacks.append(instantiate(cb))
        callbacks.append(RngState())  # resumed epochs replay the same random streams
        if quiet and checkpoint_dir is not None:
            # One file, last.ckpt, rewritten every `split_checkpoint_every` epochs.
            callbacks.append(ModelCheckpoint(dirpath=checkpoint_dir, filename="last", save_top_k=1, monitor=None,
                                             every_n_epochs=int(cfg.get("split_checkpoint_every", 5)),
                                             enable_version_counter=False, save_last=False))
        loggers = []
        if quiet and curve_dir is not None:
            from lightning.pytorch.loggers import CSVLogger

            loggers = [CSVLogger(save_dir=str(curve_dir), name="", version="")]
        if not quiet:
            loggers = [instantiate(lg) for lg in (cfg.get("logger") or {}).values() if lg and "_target_" in lg]
        overrides = dict(callbacks=callbacks, logger=loggers or False)
        if quiet:
            overrides.update(enable_checkpointing=checkpoint_dir is not None, enable_progress_bar=False,
                             enable_model_summary=False)
        return instantiate(cfg.trainer, **overrides)

    return make


def build_model(cfg: DictConfig, datamodule, state_dir: Path | None = None) -> ModelSpec:
    """`state_dir`: keep finished splits (and the split in training) there for resume=true."""
    model_cfg = cfg.model
    resume = bool(cfg.get("resume", False))
    variants = tuple(cfg.get("evaluate_variants") or ())
    unknown = sorted(set(variants) - set(VARIANTS))
    if unknown:
        raise GraspkitError(f"evaluate_variants: unknown {unknown} (known: {', '.join(VARIANTS)})")
    state = dict(state_dir=state_dir, resume=resume, writer=global_rank() == 0, variants=variants)
    has_est, has_mod = "estimator" in model_cfg, "module" in model_cfg
    if has_est == has_mod:
        raise GraspkitError(f"model config '{model_cfg.get('name')}' needs exactly one of 'estimator' or 'module'")
    if variants and has_est:
        raise GraspkitError(f"evaluate_variants applies to the nets; '{model_cfg.get('name')}' is a scikit-learn model")
    if variants and state_dir is None:
        raise GraspkitError("evaluate_variants needs the run's protocol_state folder")
    seed = int(cfg.seed)
    if has_est:
        probe = instantiate(model_cfg.estimator)
        # classifiers: fit/predict/predict_proba; dense-output models (maps): fit/predict_outputs
        if not (hasattr(probe, "fit") and (hasattr(probe, "predict_proba") or hasattr(probe, "predict_outputs"))):
            raise GraspkitError(f"{type(probe).__name__} is not a scikit-learn-style estimator (fit and predict_proba or predict_outputs)")
        make = lambda k=0: instantiate(model_cfg.estimator)  # noqa: E731
        return EstimatorSpec(model_cfg.name, make, final_make=make, **state)
    module_factory = instantiate(model_cfg.module)
    target = getattr(module_factory, "func", module_factory)
    if not (isinstance(target, type) and issubclass(target, L.LightningModule)):
        raise GraspkitError(f"model.module must be a (partial) LightningModule, got {target!r}")
    quiet_lightning()
    trainer_factory = _trainer_factory(cfg)
    # The final (exported) fit checkpoints where the model_checkpoint callback writes.
    final_dir = ((cfg.get("callbacks") or {}).get("model_checkpoint", {}) or {}).get("dirpath")
    final_dir = Path(final_dir) if final_dir else None

    def final(attempt: int = 0) -> LightningEstimator:
        # a reseeded retry (attempt > 0) starts afresh: nothing to resume from
        return LightningEstimator(module_factory, datamodule, trainer_factory, seed=seed + FINAL_RESEED * attempt,
                                  resume=resume and attempt == 0, final=True, checkpoint_dir=final_dir)

    return NetSpec(model_cfg.name,
                   lambda k: LightningEstimator(module_factory, datamodule, trainer_factory, seed=seed + k, resume=resume),
                   final_make=final, checkpoint_dir=final_dir, **state)


FINAL_RESEED = 1000  # a reseeded final fit's seed offset per attempt (beyond any split's seed + k)


def model_settings(cfg: DictConfig) -> dict:
    body = cfg.model.get("estimator") or cfg.model.get("module")
    return OmegaConf.to_container(body, resolve=True)
