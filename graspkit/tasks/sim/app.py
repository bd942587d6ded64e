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

from graspkit import REPO_ROOT
from graspkit.errors import GraspkitError
from graspkit.tasks.sim.jobs import one_line, run_job
from graspkit.tasks.sim.object_sets import mesh_set, object_set
from graspkit.tasks.sim.settings import CACHE, load_reach, top_down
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


def make_planner(cfg, sim_cfg: SimConfig):
    """The job's planner: a name, a key of `planners`, an import path, an export folder, or a
    planner config with `_target_` (instantiated by Hydra); `view` overrides the one it works from."""
    from omegaconf import DictConfig

    from graspkit.tasks.sim.planners import check_planner, load_planner

    spec = cfg.planner
    if isinstance(spec, str) and cfg.get("planners") and spec in cfg.planners:
        spec = cfg.planners[spec]
    if isinstance(spec, DictConfig):
        if "_target_" not in spec:
            raise GraspkitError("a planner config needs a _target_ (an import path to the planner's class)")
        from hydra.utils import instantiate

        planner = check_planner(instantiate(spec), str(spec._target_))
    else:
        planner = load_planner(str(spec), top_down(sim_cfg))
    if cfg.get("decode"):
        if not hasattr(planner, "set_decode"):
            raise GraspkitError(f"decode settings apply to a grasp6d export, not planner '{cfg.planner}'")
        from omegaconf import OmegaConf

        planner.set_decode(OmegaConf.to_container(cfg.decode))
    if hasattr(planner, "protocol"):  # a planner that ranks by the rule its grasps are judged by
        planner.protocol = sim_cfg.protocol.name
    if cfg.get("view"):
        from sim.camera import VIEWS

        if cfg.view not in VIEWS:
            raise GraspkitError(f"unknown view '{cfg.view}' ({', '.join(VIEWS)})")
        planner.view = str(cfg.view)
    return planner


def job(cfg) -> float:
    """simulate.py: one planner, one scene type, one seed, into the Hydra run folder."""
    from omegaconf import OmegaConf

    section = OmegaConf.to_container(cfg.sim, resolve=True)
    sim_cfg = SimConfig.from_dict(section)
    mode = cfg.get("mode", "benchmark")
    if mode == "labels":
        return label_job(cfg, sim_cfg)
    if mode == "labels6d":
        return labels6d_job(cfg, sim_cfg)
    if mode != "benchmark":
        raise GraspkitError(f"mode must be benchmark, labels or labels6d, not {mode!r}")
    planner = make_planner(cfg, sim_cfg)
    assets, left_out = object_set(sim_cfg, str(cfg.scene), str(cfg.meshes), Path(cfg.meshes_dir), int(cfg.test_every))
    out = Path(cfg.paths.output_dir)
    metrics = run_job(planner, str(cfg.scene), int(cfg.seed), sim_cfg, assets, out, int(cfg.rounds), int(cfg.objects),
                      int(cfg.poses), bool(cfg.pictures), load_reach(sim_cfg) if cfg.get("puma560") else None)
    from graspkit.environment import environment

    metrics["left_out"] = left_out
    metrics["meshes"] = sorted(assets)
    metrics["object_set"] = (f"vgn {cfg.scene}/{cfg.meshes}" if sim_cfg.protocol.objects == "vgn"
                             else f"ycb {cfg.meshes}")
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2, sort_keys=True) + "\n")
    (out / "environment.json").write_text(json.dumps(environment(), indent=2, sort_keys=True) + "\n")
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
