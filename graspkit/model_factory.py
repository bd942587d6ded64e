"""Turns a model config into estimator factories: one code path for scikit-learn-style
estimators and LightningModules (behind LightningEstimator)."""

from __future__ import annotations

import logging
import warnings
from dataclasses import dataclass
from typing import Callable

import lightning as L
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from graspkit.errors import GraspkitError
from models.lightning_estimator import LightningEstimator


def quiet_lightning() -> None:
    """Lightning's per-fit banners (GPU available, tips, max_epochs reached) drown the CV bar."""
    for name in ("lightning", "lightning.pytorch", "lightning.fabric", "pytorch_lightning"):
        logging.getLogger(name).setLevel(logging.ERROR)
    warnings.filterwarnings("ignore", message=".*does not have many workers.*")
    warnings.filterwarnings("ignore", message=".*litlogger.*")
    warnings.filterwarnings("ignore", message=".*GPU available but not used.*")
    warnings.filterwarnings("ignore", message=".*Total length of .* across ranks is zero.*")  # no val split


@dataclass
class ModelSpec:
    name: str
    kind: str  # "estimator" or "lightning"
    make: Callable[[int], object]  # split index -> fresh estimator


def _trainer_factory(cfg: DictConfig) -> Callable[..., L.Trainer]:
    def make(quiet: bool = True) -> L.Trainer:
        callbacks = []
        for name, cb in (cfg.get("callbacks") or {}).items():
            if cb is None or "_target_" not in cb:
                continue
            if quiet and name != "early_stopping":  # folds: no checkpoints or progress bars
                continue
            callbacks.append(instantiate(cb))
        loggers = []
        if not quiet:
            loggers = [instantiate(lg) for lg in (cfg.get("logger") or {}).values() if lg and "_target_" in lg]
        overrides = dict(callbacks=callbacks, logger=loggers or False)
        if quiet:
            overrides.update(enable_checkpointing=False, enable_progress_bar=False, enable_model_summary=False)
        return instantiate(cfg.trainer, **overrides)

    return make


def build_model(cfg: DictConfig, datamodule) -> ModelSpec:
    model_cfg = cfg.model
    has_est, has_mod = "estimator" in model_cfg, "module" in model_cfg
    if has_est == has_mod:
        raise GraspkitError(f"model config '{model_cfg.get('name')}' needs exactly one of 'estimator' or 'module'")
    seed = int(cfg.seed)
    if has_est:
        probe = instantiate(model_cfg.estimator)
        # classifiers: fit/predict/predict_proba; dense-output models (maps): fit/predict_outputs
        if not (hasattr(probe, "fit") and (hasattr(probe, "predict_proba") or hasattr(probe, "predict_outputs"))):
            raise GraspkitError(f"{type(probe).__name__} is not a scikit-learn-style estimator (fit and predict_proba or predict_outputs)")
        return ModelSpec(model_cfg.name, "estimator", lambda k: instantiate(model_cfg.estimator))
    module_factory = instantiate(model_cfg.module)
    target = getattr(module_factory, "func", module_factory)
    if not (isinstance(target, type) and issubclass(target, L.LightningModule)):
        raise GraspkitError(f"model.module must be a (partial) LightningModule, got {target!r}")
    quiet_lightning()
    trainer_factory = _trainer_factory(cfg)
    return ModelSpec(
        model_cfg.name,
        "lightning",
        lambda k: LightningEstimator(module_factory, datamodule, trainer_factory, seed=seed + k),
    )


def model_settings(cfg: DictConfig) -> dict:
    body = cfg.model.get("estimator") or cfg.model.get("module")
    return OmegaConf.to_container(body, resolve=True)
