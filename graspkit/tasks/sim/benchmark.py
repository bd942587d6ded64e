"""The physics benchmark as a library, as VGN's `clutter_removal.run(grasp_plan_fn)` is:
`graspkit.sim.run(planner, protocol="vgn", scene="packed", rounds=10, seed=0)` returns the attempt
records and the metrics that `python simulate.py` writes, through the same job (`benchmark`) that
simulate.py, the tuner and the notebooks run. docs/planner_api.md documents the types.

    import graspkit.sim
    result = graspkit.sim.run("antipodal", protocol="edge", scene="pile", rounds=5)
    result.metrics["gsr"], result.records[0]["outcome"]
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from graspkit.errors import GraspkitError
from graspkit.tasks.sim.jobs import run_job
from graspkit.tasks.sim.object_sets import object_set
from graspkit.tasks.sim.planners import check_planner, resolve_planner
from graspkit.tasks.sim.settings import compose, load_reach, top_down
from sim.config import SimConfig


@dataclass
class Result:
    """One job: `metrics` (metrics.json's), `records` (attempts.jsonl's rows, one per attempt) and
    `rounds` (rounds.csv's rows)."""

    metrics: dict
    records: list[dict] = field(default_factory=list)
    rounds: list[dict] = field(default_factory=list)


def sim_config(cfg) -> SimConfig:
    from omegaconf import OmegaConf

    return SimConfig.from_dict(OmegaConf.to_container(cfg.sim, resolve=True))


def make_planner(cfg, sim_cfg: SimConfig, planner=None):
    """The job's planner: `planner` if given (any form `resolve_planner` takes), else cfg.planner:
    a registry name, a key of `planners`, an import path, an export folder, or a planner config
    with `_target_` (instantiated by Hydra). Then the job's `decode` settings, the protocol a
    planner ranks by, and the view: simulate.py's view=, else the protocol's, else the planner's."""
    from omegaconf import DictConfig, OmegaConf

    spec = cfg.planner if planner is None else planner
    if isinstance(spec, DictConfig):
        if "_target_" not in spec:
            raise GraspkitError("a planner config needs a _target_ (an import path to the planner's class)")
        from hydra.utils import instantiate

        made = check_planner(instantiate(spec), str(spec._target_))
    else:
        aliases = OmegaConf.to_container(cfg.planners, resolve=True) if cfg.get("planners") else {}
        made = resolve_planner(spec, top_down(sim_cfg), aliases)
    if cfg.get("decode"):
        if not hasattr(made, "set_decode"):
            raise GraspkitError(f"decode settings apply to a planner with settings (antipodal, a grasp6d export), "
                                f"not planner '{made.name}'")
        made.set_decode(OmegaConf.to_container(cfg.decode))
    if hasattr(made, "protocol"):  # a planner that ranks by the rule its grasps are judged by
        made.protocol = sim_cfg.protocol.name
    view = cfg.get("view") or sim_cfg.protocol.view
    if view:
        from sim.camera import VIEWS

        if view not in VIEWS:
            raise GraspkitError(f"unknown view '{view}' ({', '.join(VIEWS)})")
        made.view = str(view)
    return made


def benchmark(cfg, planner=None, out: Path | None = None, progress: bool = True) -> Result:
    """One benchmark job of a composed config (simulate.py's): one planner, one scene type, one
    seed. With `out`, it writes attempts.jsonl, rounds.csv, metrics.json and environment.json there."""
    from graspkit.environment import environment
    from sim.worlds import world_kind

    sim_cfg = sim_config(cfg)
    made = make_planner(cfg, sim_cfg, planner)
    kind = world_kind(sim_cfg)
    from omegaconf import OmegaConf

    source = OmegaConf.select(cfg, kind.source_key)  # the folder its objects come from (tools: tools.dir)
    if source is None:
        raise GraspkitError(f"world kind '{kind.name}' reads its objects from {kind.source_key}=PATH")
    assets, left_out = object_set(sim_cfg, str(cfg.scene), str(cfg.meshes), Path(source), int(cfg.test_every))
    metrics, records, rounds = run_job(made, str(cfg.scene), int(cfg.seed), sim_cfg, assets, out, int(cfg.rounds),
                                       int(cfg.objects), int(cfg.poses), bool(cfg.pictures) and out is not None,
                                       load_reach(sim_cfg) if cfg.get("puma560") else None, progress=progress)
    metrics["left_out"] = left_out
    if cfg.get("tag"):
        metrics["tag"] = str(cfg.tag)
    metrics["meshes"] = sorted(assets)
    metrics["object_set"] = kind.label(str(cfg.scene), str(cfg.meshes))
    if out is not None:
        out = Path(out)
        (out / "metrics.json").write_text(json.dumps(metrics, indent=2, sort_keys=True) + "\n")
        (out / "environment.json").write_text(json.dumps(environment(), indent=2, sort_keys=True) + "\n")
    return Result(metrics, records, rounds)


def run(planner, protocol: str = "vgn", scene: str = "packed", rounds: int = 10, seed: int = 0, *,
        objects: int = 5, poses: int = 4, meshes: str = "test", view: str | None = None, overrides=(),
        out: Path | None = None, pictures: bool = False, progress: bool = False) -> Result:
    """Benchmark `planner` (an object with plan(sensor, rng), a function of the observation, a
    registry name, an import path or an export folder) under a protocol (vgn, vgn_checked, edge,
    strict): `rounds` rounds of clutter removal (scene pile or packed) or, for `single`, each test
    mesh alone in `poses` poses. Round r of seed s is scene s * 100000 + r, as in simulate.py.
    `overrides` are more simulate.py overrides (e.g. "sim.protocol.approach=stop")."""
    settings = [f"protocol={protocol}", f"scene={scene}", f"rounds={int(rounds)}", f"seed={int(seed)}",
                f"objects={int(objects)}", f"poses={int(poses)}", f"meshes={meshes}", f"pictures={str(bool(pictures)).lower()}"]
    if view is not None:
        settings.append(f"view={view}")
    cfg = compose([*settings, *overrides])
    return benchmark(cfg, planner=planner, out=out, progress=progress)
