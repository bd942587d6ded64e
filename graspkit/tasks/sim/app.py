"""The physics benchmark's one front end, a Hydra app over conf/simulate.yaml: `python simulate.py
...` and `graspkit sim ...` are this app (the same options, `--help`, `-m` sweeps and launchers).

    graspkit sim planner=antipodal protocol=vgn scene=packed view=side rounds=20 seed=0
    graspkit sim -m experiment=sim_vgn                       (VGN's table; experiment=sim_grasp: the strict one)
    graspkit sim mode=labels labels.folder=logs/sim_labels labels.shards=30   (grasp labels from physics)
    graspkit sim experiment=labels6d labels6d.shards=500                      (6-DoF labels, VGN's recipe)
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from graspkit.root import REPO_ROOT
from graspkit.errors import GraspkitError
from graspkit.tasks.sim.benchmark import benchmark, sim_config
from graspkit.tasks.sim.jobs import one_line
from graspkit.tasks.sim.object_sets import mesh_set
from graspkit.tasks.sim.settings import CACHE, top_down
from graspkit.tasks.sim.tables import write_summary
from sim.config import SimConfig

os.environ.setdefault("HYDRA_FULL_ERROR", "1")


def label_job(cfg, sim_cfg: SimConfig) -> float:
    """simulate.py mode=labels: one range of shards of a grasp-label folder (train meshes)."""
    from omegaconf import OmegaConf

    from sim.labels import LabelConfig, generate

    lab = OmegaConf.to_container(cfg.labels, resolve=True)
    lc = LabelConfig.from_dict(lab.get("settings"))
    only = lab.get("only")
    if only:
        from perception.clutter import mesh_split

        train = mesh_split([p.stem for p in Path(cfg.meshes_dir).glob("*.ply")], int(cfg.test_every))["train"]
        if any(n not in train for n in only):
            raise GraspkitError(f"labels.only takes train meshes, not {[n for n in only if n not in train]}")
    assets, _ = mesh_set(sim_cfg, Path(cfg.meshes_dir), "train", int(cfg.test_every), names=list(only) if only else None)
    first, n = int(lab["first"]), int(lab["shards"])
    manifest = generate(Path(lab["folder"]), range(first, first + n), Path(cfg.meshes_dir), sorted(assets), sim_cfg, lc,
                        top_down(sim_cfg), int(lab.get("seed", 0)), int(lab.get("jobs", 2)), CACHE)
    return float(len(manifest["shards"]))


def labels6d_job(cfg, sim_cfg: SimConfig) -> float:
    """simulate.py mode=labels6d: one range of shards of a 6-DoF grasp-label folder (VGN's train sets)."""
    from omegaconf import OmegaConf

    from sim.labels6d import Labels6DConfig, generate, summary

    lab = OmegaConf.to_container(cfg.labels6d, resolve=True)
    lc = Labels6DConfig.from_dict(lab.get("settings"))
    first, n = int(lab["first"]), int(lab["shards"])
    manifest = generate(Path(lab["folder"]), range(first, first + n), sim_cfg, lc, int(lab.get("seed", 0)),
                        int(lab.get("jobs", 2)))
    print(json.dumps(summary(manifest)))
    return float(len(manifest["shards"]))


def job(cfg) -> float:
    """simulate.py: one planner, one scene type, one seed, into the Hydra run folder."""
    mode = cfg.get("mode", "benchmark")
    if mode not in ("benchmark", "labels", "labels6d"):
        raise GraspkitError(f"mode must be benchmark, labels or labels6d, not {mode!r}")
    sim_cfg = sim_config(cfg)
    if mode == "labels":
        return label_job(cfg, sim_cfg)
    if mode == "labels6d":
        return labels6d_job(cfg, sim_cfg)
    metrics = benchmark(cfg, out=Path(cfg.paths.output_dir)).metrics
    print(one_line(metrics))
    return float(metrics["gsr"] or 0.0)


try:
    from hydra.experimental.callback import Callback
except ImportError:  # pragma: no cover - hydra is a dependency
    Callback = object


class SimSummary(Callback):
    """At the end of a simulate.py multirun: sim_table.md and summary.json in the sweep folder."""

    def on_multirun_end(self, config, **kwargs) -> None:
        if config.get("mode", "benchmark") != "benchmark":  # label jobs write their manifest, not a table
            return
        try:
            path = write_summary(Path(config.hydra.sweep.dir))
        except GraspkitError as exc:
            print(f"no summary: {exc}")
            return
        print(path.read_text())


def main() -> None:
    """The Hydra app (sys.argv holds its overrides); errors are one line and exit code 2."""
    import hydra

    import graspkit.config  # noqa: F401  (registers the config resolvers)
    from graspkit.errors import run_cli

    @hydra.main(config_path=str(REPO_ROOT / "conf"), config_name="simulate", version_base="1.3")
    def app(cfg) -> float:
        return run_cli(lambda: job(cfg))

    run_cli(app)
