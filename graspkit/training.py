"""What train.py runs: data -> protocol (CV) -> metrics -> final fit -> export."""

from __future__ import annotations

import json
import logging
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import lightning as L
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

import graspkit.config  # noqa: F401  (config resolvers, for composed configs)
from graspkit.environment import environment
from graspkit.errors import GraspkitError
from graspkit.export import quantize_mode, staged_dir, write_meta
from graspkit.model_factory import ModelSpec, build_model, model_settings
from graspkit.resume import global_rank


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
    for key in ("task", "description"):  # which task it belongs to and its help line: not constructor arguments
        data.pop(key, None)
    return instantiate(data)


def check_strategy(cfg: DictConfig) -> None:
    """Lightning starts DDP ranks by re-running the command line; inside a local multirun
    each rank would re-run the whole sweep. Clusters start ranks themselves (submitit)."""
    strategy = str(cfg.get("trainer", {}).get("strategy", "") or "")
    if not strategy.startswith("ddp") or strategy.startswith("ddp_spawn"):
        return
    try:
        from hydra.core.hydra_config import HydraConfig
        from hydra.types import RunMode

        hc = HydraConfig.get()
    except ValueError:  # not under @hydra.main (tests compose configs directly)
        return
    if hc.mode == RunMode.MULTIRUN and "submitit" not in str(hc.launcher.get("_target_", "")):
        raise GraspkitError("trainer=ddp in a local multirun would start every rank on the whole sweep; "
                            "run the jobs one at a time, or use hydra/launcher=slurm")


def train(cfg: DictConfig) -> float:
    rank = global_rank()
    # DDP ranks > 0 run the same fits (every collective needs them) in a scratch folder, so a
    # run leaves one set of outputs: rank 0's.
    output_dir = Path(cfg.paths.output_dir) if rank == 0 else Path(tempfile.mkdtemp(prefix=f"graspkit-rank{rank}-"))
    output_dir.mkdir(parents=True, exist_ok=True)
    try:
        return _train(cfg, output_dir, rank)
    finally:
        if rank != 0:
            shutil.rmtree(output_dir, ignore_errors=True)


def is_multirun() -> bool:
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode
    return HydraConfig.initialized() and HydraConfig.get().mode == RunMode.MULTIRUN


def check_resume(cfg: DictConfig) -> None:
    """resume=true in a folder with nothing saved is a mistyped or fresh hydra.run.dir: say so
    rather than silently start again from scratch."""
    if not cfg.get("resume", False):
        return
    run = Path(cfg.paths.output_dir)
    if not any(p.exists() for p in (run / "protocol_state", run / "checkpoints" / "last.ckpt")):
        if is_multirun() and run.parent.is_dir() and any(run.parent.glob("*/protocol_state")):
            # a stopped sweep resumed: the jobs it had not reached start from the beginning
            print(f"resume=true: {run.name} had not started; training it from the start", flush=True)
            return
        raise GraspkitError(f"resume=true but {run} holds no saved run (protocol_state/ or checkpoints/last.ckpt); "
                            "pass the stopped run's folder as hydra.run.dir=..., or drop resume=true")


def _train(cfg: DictConfig, output_dir: Path, rank: int) -> float:
    L.seed_everything(int(cfg.seed), workers=True, verbose=False)
    check_pairing(cfg)
    check_resume(cfg)
    check_strategy(cfg)
    task = instantiate(cfg.task.runner)
    datamodule = instantiate_datamodule(cfg)
    datamodule.setup()
    # Finished splits live in the run dir (rank 0 writes, every rank reads) for resume=true.
    model = build_model(cfg, datamodule, state_dir=Path(cfg.paths.output_dir) / "protocol_state")
    check_model(task, model)
    if cfg.get("export", True):  # before hours of protocol
        model.check_export(quantize_mode(cfg))
    protocol = instantiate(cfg.task.protocol)

    started = time.perf_counter()
    predictions = task.cross_validate(model, datamodule, protocol)
    metrics = task.evaluate(predictions, datamodule, output_dir, model.name)
    for variant in model.variants:  # the same splits' nets, predicting as `variant`: <variant>/<metric> beside each figure
        again = task.cross_validate(model.variant_predictions(variant), datamodule, protocol)
        (output_dir / variant).mkdir(exist_ok=True)
        figures = task.evaluate(again, datamodule, output_dir / variant, model.name)
        metrics.update({f"{variant}/{k}": v for k, v in figures.items()})
    # Wall times go to timing.json: metrics.json is the same for two runs with one seed.
    # a resumed run: the splits it read back count with their own times (saved splits from
    # before those were kept: the stopped run's timing.json, if it finished)
    seconds = time.perf_counter() - started + sum(s.resumed_seconds for s in model.states)
    previous = output_dir / "timing.json"
    if any(s.untimed for s in model.states) and previous.is_file():
        seconds += float(json.loads(previous.read_text()).get("time/cv_seconds", 0.0))
    timing = {"time/cv_seconds": round(seconds, 3)}
    name = cfg.get("optimized_metric")
    if name and name not in metrics:  # before anything is written: a sweep's metric typo fails clean
        raise GraspkitError(f"optimized_metric '{name}' is not among the metrics: {sorted(metrics)}")

    if cfg.get("export", True):
        fit_and_export(task, model, datamodule, output_dir / "export", cfg)

    write_json_atomic(output_dir / "timing.json", timing)
    write_json_atomic(output_dir / "environment.json", environment())
    write_json_atomic(output_dir / "metrics.json", metrics)
    if rank == 0:
        task.print_report(metrics, model.name, cfg.model.get("paper") or {}, output_dir)
    return float(metrics[name]) if name else None


def export_run(cfg: DictConfig, folder: Path) -> Path:
    """Re-export a finished run (export.py): Lightning models from the run's
    checkpoints/last.ckpt without training again (a checkpoint short of max_epochs is trained
    to the end, as resume=true would), estimators refit with the run's config and seed (the
    fits are deterministic). Written atomically: a failure leaves no half-written folder."""
    L.seed_everything(int(cfg.seed), workers=True, verbose=False)
    check_pairing(cfg)
    task = instantiate(cfg.task.runner)
    datamodule = instantiate_datamodule(cfg)
    datamodule.setup()
    model = build_model(cfg, datamodule)
    check_model(task, model)
    model.check_reexport()
    return fit_and_export(task, model, datamodule, folder, cfg).folder


def check_model(task, model: ModelSpec) -> None:
    if getattr(task, "nets_only", False) and not model.is_net:
        raise GraspkitError(f"{task.name} models are nets (a 'module' config), not the scikit-learn model {model.name!r}")


FINAL_ATTEMPTS = 3  # a final fit the task's check_fit rejects is retried with a new seed, this often in all


@dataclass
class Fitted:
    folder: Path  # the export
    estimator: object  # the in-memory model the export was written from


def fit_and_export(task, model: ModelSpec, dm, folder: Path, cfg: DictConfig) -> Fitted:
    """The exported model, for every task and both kinds of model: the task's final training set
    (`task.final_data`) fitted by the model's final estimator, its artifact (ONNX or skops) and
    model.json (the task's `export_metadata`, after the fit its optional `fitted_metadata`),
    written atomically. A task's optional `check_fit(est, X, y)` names what makes a fit
    degenerate (a net whose maps collapsed); such a fit is retried with a new seed."""
    X, y = task.final_data(dm, cfg)
    quantize = quantize_mode(cfg)
    model.check_export(quantize)
    meta = {"task": task.name, "model": model.name, "settings": model_settings(cfg), **task.export_metadata(dm, cfg)}
    check = getattr(task, "check_fit", None)
    rejected = []
    reused = getattr(task, "fitted_final", lambda: None)()  # a task may export a protocol split's fit instead
    with staged_dir(folder) as tmp:
        for attempt in range(FINAL_ATTEMPTS):
            est = reused if reused is not None else model.final(attempt).fit(X, y)
            problem = check(est, X, y) if check is not None else None
            if problem is None:
                break
            rejected.append({"seed": getattr(est, "seed", None), "problem": problem})
            reused = None  # a degenerate split fit: refit as any other
            model.discard(est)
            logging.getLogger("graspkit").warning("final fit of %s (seed %s) is degenerate: %s; refitting with a new seed",
                                                  model.name, getattr(est, "seed", None), problem)
        else:
            raise GraspkitError(f"the final fit of {model.name} stayed degenerate over {FINAL_ATTEMPTS} seeds: {problem}")
        if reused is not None:
            meta["final_fit"] = {"refit": False, "trained_on": "the protocol's training split"}
        if rejected:
            meta["final_fit"] = {"seed": getattr(est, "seed", None), "rejected": rejected}
        input_name, output_names = task.export_io
        meta.update(model.export(est, tmp, X[:2], input_name, output_names, quantize))
        after = getattr(task, "fitted_metadata", None)
        if after is not None:
            meta.update(after(est, dm, X, tmp))
        write_meta(tmp, meta)
    return Fitted(folder, est)
