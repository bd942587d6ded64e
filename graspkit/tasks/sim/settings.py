"""The physics benchmark's settings: conf/sim/default.yaml as a SimConfig, the planar
collision-checked sampler it configures, and the PUMA560 reach check."""

from __future__ import annotations

from pathlib import Path

from graspkit.root import REPO_ROOT
from graspkit.errors import GraspkitError
from sim.config import SimConfig

DEFAULT_CONFIG = REPO_ROOT / "conf" / "sim" / "default.yaml"
from sim.worlds import CACHE  # noqa: E402,F401  (convex decompositions and URDFs, built once per mesh)


def read_sim_config(path: Path | None = None, overrides: dict | None = None) -> SimConfig:
    import yaml

    path = Path(path or DEFAULT_CONFIG)
    if not path.is_file():
        raise GraspkitError(f"sim config not found: {path}")
    body = yaml.safe_load(path.read_text()) or {}
    for section, values in (overrides or {}).items():
        body.setdefault(section, {}).update(values)
    return SimConfig.from_dict(body)


def load_reach(cfg: SimConfig):
    from perception.puma560 import Puma560Reach

    return Puma560Reach(cfg.arm.T_world_base(), cfg.arm.flange_offset, cfg.gripper.tcp_offset)


def top_down(cfg: SimConfig):
    from graspkit.tasks.sim.planners import TopDown

    t = cfg.top_down
    return TopDown(grasp_depth=t.grasp_depth, table_clearance=t.table_clearance, collision_check=t.collision_check,
                   finger_length=cfg.gripper.finger_length, max_opening=cfg.gripper.max_opening,
                   palm_above_tcp=cfg.gripper.tcp_offset - 0.05, workspace=cfg.world.workspace)


def compose(overrides=()):
    """conf/simulate.yaml composed with Hydra overrides, as simulate.py composes it; a bad override
    (an unknown protocol, cell or key) is a one-line error."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.errors import HydraException

    import graspkit.config  # noqa: F401  (the config resolvers)

    overrides = [str(o) for o in overrides]
    try:
        with initialize_config_dir(config_dir=str(REPO_ROOT / "conf"), version_base="1.3"):
            return hydra_compose("simulate", overrides=overrides)
    except HydraException as exc:
        why = " ".join(str(exc).split()).split(" Config search path")[0]
        raise GraspkitError(f"bad benchmark settings ({why[:200]})") from None


def protocol_config(name: str, overrides: tuple = ()) -> SimConfig:
    """The SimConfig simulate.py composes for `protocol=<name>` (more `overrides` of conf/simulate.yaml after it)."""
    from omegaconf import OmegaConf

    cfg = compose([f"protocol={name}", *overrides])
    return SimConfig.from_dict(OmegaConf.to_container(cfg.sim, resolve=True))
