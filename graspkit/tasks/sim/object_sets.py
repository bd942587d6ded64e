"""The objects a physics job uses, from its world kind (sim/worlds.py): graspkit's train or test
YCB meshes, or VGN's URDF sets (as VGN or Edge load them)."""

from __future__ import annotations

from pathlib import Path

from sim.config import SimConfig
from sim.worlds import world_kind


def mesh_set(cfg: SimConfig, meshes_dir: Path, which: str = "test", test_every: int = 4,
             names: list[str] | None = None) -> tuple[dict, list[str]]:
    """(the graspable assets of the train or test YCB families, the names left out as too wide)."""
    return world_kind("ycb").object_set(cfg, "single", which, meshes_dir, test_every, names=names)


def object_set(cfg: SimConfig, scene: str, which: str, meshes_dir: Path, test_every: int = 4) -> tuple[dict, list[str]]:
    """The objects a job uses: the world kind's train or test set for the scene type."""
    return world_kind(cfg).object_set(cfg, scene, which, meshes_dir, test_every)
