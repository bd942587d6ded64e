"""The objects a physics job uses: graspkit's train or test YCB meshes, or VGN's URDF sets."""

from __future__ import annotations

from pathlib import Path

from graspkit.errors import GraspkitError
from graspkit.tasks.sim.settings import CACHE
from sim.config import SimConfig


def mesh_set(cfg: SimConfig, meshes_dir: Path, which: str = "test", test_every: int = 4,
             names: list[str] | None = None) -> tuple[dict, list[str]]:
    """(the graspable assets of the train or test YCB families, the names left out as too wide)."""
    from perception.clutter import mesh_split
    from sim.objects import graspable, load_assets

    meshes_dir = Path(meshes_dir)
    found = sorted(p.stem for p in meshes_dir.glob("*.ply"))
    if not found:
        raise GraspkitError(f"no .ply meshes in {meshes_dir}")
    if names is None:
        if which not in ("train", "test"):
            raise GraspkitError(f"meshes must be train or test, not '{which}'")
        names = mesh_split(found, test_every)[which]
    assets = load_assets(meshes_dir, list(names), cfg.objects, CACHE)
    return graspable(assets, cfg.gripper.max_opening)


def object_set(cfg: SimConfig, scene: str, which: str, meshes_dir: Path, test_every: int = 4) -> tuple[dict, list[str]]:
    """The objects a job uses: under VGN's protocols VGN's URDF set for the scene type
    (data/vgn_objects/<packed|pile>/<train|test>), else graspkit's graspable YCB meshes."""
    if cfg.protocol.objects == "vgn":
        from sim.vgn import DATA, load_urdf_set

        if which not in ("train", "test"):
            raise GraspkitError(f"meshes must be train or test, not '{which}'")
        if scene not in ("packed", "pile"):
            raise GraspkitError(f"protocol {cfg.protocol.name} runs packed or pile scenes, not '{scene}' "
                                "(single objects: protocol=strict scene=single)")
        return load_urdf_set(DATA / scene / which), []
    return mesh_set(cfg, meshes_dir, which, test_every)
