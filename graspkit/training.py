"""What train.py runs: data -> protocol (CV) -> metrics -> final fit -> export."""

from __future__ import annotations

import json
import time
from pathlib import Path

import lightning as L
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from graspkit.errors import GraspkitError
from graspkit.model_factory import build_model


def write_json_atomic(path: Path, payload) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(payload, indent=2, sort_keys=True, ensure_ascii=False) + "\n")
    tmp.replace(path)


def check_pairing(cfg: DictConfig) -> None:
    """Model and data configs name the task they belong to; a wrong pair is a config error,
    not a crash deep inside a fit."""
    task = cfg.task.name
    for group in ("model", "data"):
        owner = cfg[group].get("task")
        if owner is not None and owner != task:
            name = cfg[group].get("name", "?")
            raise GraspkitError(f"{group} '{name}' belongs to task '{owner}', not to task '{task}' "
                                f"(pick a {group} of task '{task}' or set task={owner})")


def instantiate_datamodule(cfg: DictConfig):
    data = OmegaConf.to_container(cfg.data, resolve=True)
    data.pop("task", None)  # which task the config belongs to, not a constructor argument
    return instantiate(data)


def train(cfg: DictConfig) -> float:
    output_dir = Path(cfg.paths.output_dir)
    output_dir.mkdir(parents=True, exist_ok=True)
    L.seed_everything(int(cfg.seed), workers=True, verbose=False)
    check_pairing(cfg)
    task = instantiate(cfg.task.runner)
    datamodule = instantiate_datamodule(cfg)
    datamodule.setup()
    model = build_model(cfg, datamodule)
    protocol = instantiate(cfg.task.protocol)

    started = time.perf_counter()
    predictions = task.cross_validate(model, datamodule, protocol)
    metrics = task.evaluate(predictions, datamodule, output_dir, model.name)
    metrics["time/cv_seconds"] = round(time.perf_counter() - started, 3)

    if cfg.get("export", True):
        task.fit_and_export(model, datamodule, output_dir / "export", cfg)

    write_json_atomic(output_dir / "metrics.json", metrics)
    task.print_report(metrics, model.name, cfg.model.get("paper") or {}, output_dir)
    name = cfg.get("optimized_metric")
    if name and name not in metrics:
        raise GraspkitError(f"optimized_metric '{name}' is not among the metrics: {sorted(metrics)}")
    return float(metrics[name]) if name else None
