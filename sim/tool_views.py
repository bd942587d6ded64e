"""Labelled views of real tools for the tool part model (datamodules/tool_parts.py): each tool dropped
and settled in the tool world (sim/tools.py, a seeded stable pose), seen by the protocol's cameras
with its depth noise, the observed cloud built as the planners build it (perception.grasp_candidates
observed_cloud), and each observed point labelled with the region (0 neither, 1 use, 2 handover) of
the nearest of the tool's 2000 labelled points, posed by the simulator."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from perception.errors import GraspkitError

CONF = Path(__file__).resolve().parents[1] / "conf"


def protocol_sim_config(protocol: str = "tools", conf_dir: Path = CONF):
    """conf/sim/default.yaml with conf/protocol/<protocol>.yaml's `sim:` section over it (what simulate.py's
    `protocol=` override gives, read without Hydra: the data layer composes no app config)."""
    import yaml
    from omegaconf import OmegaConf

    from sim.config import SimConfig

    path = Path(conf_dir) / "protocol" / f"{protocol}.yaml"
    if not path.is_file():
        raise GraspkitError(f"unknown protocol '{protocol}': {path} not found")
    base = yaml.safe_load((Path(conf_dir) / "sim" / "default.yaml").read_text()) or {}
    over = (yaml.safe_load(path.read_text()) or {}).get("sim") or {}
    return SimConfig.from_dict(OmegaConf.to_container(OmegaConf.merge(base, over), resolve=True))


def tool_views(asset, sim_cfg, seed: int, views=("side", "overhead"), workspace: float = 0.6) -> list[dict]:
    """One seeded stable pose of `asset`, seen from each of `views`: per view a dict with `points`,
    `normals` (the observed cloud, world frame), `colours` (RGB in [0, 1] at each point's pixel),
    `labels` (region per point) and `view`."""
    from scipy.spatial import cKDTree

    from perception.grasp_candidates import CandidateConfig, checked_views, observed_cloud
    from perception.tool_parts import point_colours
    from sim.labels6d import render_view
    from sim.worlds import world_kind

    kind = world_kind(sim_cfg)
    if kind.name != "tools":
        raise GraspkitError(f"tool views need the tools protocol's world, not '{kind.name}'")
    world, hand = kind.make(sim_cfg)
    try:
        world.generate("tool", {asset.name: asset}, 1, int(seed))
        truth = kind.truth(world)
        posed = world.posed_meshes()
    finally:
        world.close()
    tree = cKDTree(truth["points"])
    ccfg = CandidateConfig(workspace=workspace, tsdf_resolution=120)
    out = []
    for k, view in enumerate(views):
        obs = render_view(posed, sim_cfg, view, [int(seed), 11, k])
        try:
            points, normals = observed_cloud(checked_views([(obs.depth, obs.K, obs.T_world_camera)], ccfg), ccfg)
        except GraspkitError:
            continue
        if len(points) < 16:
            continue
        _, idx = tree.query(points)
        out.append({"points": points.astype(np.float32), "normals": normals.astype(np.float32),
                    "colours": point_colours(points, obs.rgb, obs.K, obs.T_world_camera),
                    "labels": np.asarray(truth["regions"])[idx].astype(np.int8), "view": view})
    return out
