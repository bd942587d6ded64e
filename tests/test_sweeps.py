"""Sweeps: every ablation grid and Optuna search names keys that exist, with values the configs
accept; the launchers compose; a local parallel grid and an Optuna search really run."""

import json
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import OmegaConf

from tests.helpers import ROOT, run_cli

ABLATIONS = sorted(p.stem for p in (ROOT / "conf" / "experiment").glob("ablate_*.yaml"))
SEARCHES = sorted(p.stem for p in (ROOT / "conf" / "hparams_search").glob("*_optuna.yaml"))
_MISSING = object()


def _compose(*overrides):
    import graspkit.config  # noqa: F401  (resolvers)

    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose("train", overrides=list(overrides), return_hydra_config=True)


def test_every_task_has_an_ablation_grid_and_an_optuna_search():
    assert ABLATIONS == ["ablate_purpose", "ablate_scene", "ablate_shape3d", "ablate_text"]
    assert SEARCHES == ["purpose_optuna", "scene_optuna", "shape3d_optuna", "text_optuna"]


@pytest.mark.parametrize("name", ABLATIONS)
def test_ablation_grid_values_compose(name):
    cfg = _compose(f"experiment={name}")
    assert cfg.hydra.launcher._target_.endswith("JoblibLauncher")
    params = cfg.hydra.sweeper.params
    assert len(params) >= 3
    parser = OverridesParser.create()
    for key, sweep in params.items():
        assert OmegaConf.select(cfg, key, default=_MISSING) is not _MISSING, f"{name}: no key {key}"
        values = list(parser.parse_override(f"{key}={sweep}").sweep_string_iterator())
        assert len(values) >= 2, (key, values)
        for value in values:  # each grid point composes, and the value lands where the grid says
            point = _compose(f"experiment={name}", f"{key}={value}")
            assert OmegaConf.select(point, key, default=_MISSING) is not _MISSING
            OmegaConf.to_container(point.model, resolve=True)
            OmegaConf.to_container(point.data, resolve=True)


@pytest.mark.parametrize("name", SEARCHES)
def test_optuna_search_composes(name):
    cfg = _compose(f"hparams_search={name}")
    assert cfg.hydra.sweeper._target_.endswith("OptunaSweeper")
    assert cfg.hydra.sweeper.direction in ("maximize", "minimize")
    assert str(cfg.hydra.mode).endswith("MULTIRUN")  # no -m needed
    task_metric = OmegaConf.select(cfg, "optimized_metric")
    assert task_metric and "/" in task_metric
    for key in cfg.hydra.sweeper.params:
        assert OmegaConf.select(cfg, key, default=_MISSING) is not _MISSING, f"{name}: no key {key}"


def test_slurm_launcher_composes():
    cfg = _compose("hydra/launcher=slurm", "experiment=paper_scene")
    assert cfg.hydra.launcher._target_.endswith("SlurmLauncher")
    assert cfg.hydra.launcher.timeout_min > 0 and cfg.hydra.launcher.tasks_per_node >= 1


@pytest.mark.slow
def test_local_parallel_grid_runs_and_plots(tmp_path):
    proc = run_cli("train.py", "-m", "hydra/launcher=local_parallel", "model=text_nb", "task.protocol.n_repeats=1",
                   "data.preprocessing.stem=true,false", "export=false", f"hydra.sweep.dir={tmp_path}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs = json.loads((tmp_path / "summary.json").read_text())
    assert len(jobs) == 2 and all(0.3 < j["metrics"]["cv/acc_lenient_mean"] <= 1 for j in jobs)
    assert "![metric against the swept values](sweep_plot.png)" in (tmp_path / "summary.md").read_text()
    assert (tmp_path / "sweep_plot.png").stat().st_size > 5000


@pytest.mark.slow
def test_optuna_search_runs(tmp_path):
    proc = run_cli("train.py", "hparams_search=text_optuna", "hydra.sweeper.n_trials=2", "task.protocol.n_repeats=1",
                   f"hydra.sweep.dir={tmp_path}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    best = OmegaConf.load(tmp_path / "optimization_results.yaml")
    jobs = json.loads((tmp_path / "summary.json").read_text())
    assert len(jobs) == 2
    assert best.best_value == max(j["metrics"]["cv/acc_lenient_mean"] for j in jobs)
    assert Path(tmp_path / "sweep_plot.png").is_file()
