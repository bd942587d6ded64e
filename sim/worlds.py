"""World kinds: what a protocol's scenes are made of. Each kind knows its object sets, their
scales and placement, its physics constants and its hand; `sim.protocol.objects` names one.

- `ycb`: graspkit's strict world (sim/world.py): the YCB meshes at their true size, V-HACD collision
  shapes, density-derived masses, the parallel-jaw hand (sim/gripper.py).
- `vgn`: VGN / GIGA's (sim/vgn.py): VGN's URDF object sets, scaled at load, their own masses and
  friction, VGN's scene generation and Panda hand; a round ends when the cropped view is empty.
- `edge`: the Edge Grasp Network's (HaojHuang/Edge-Grasp-Network `simulator/`): VGN's object sets and
  scene generation, but every body it loads (the hand's base included) gets Edge's mass and friction,
  and bodies above the workspace cube stay (constants below, each from Edge's code).

A new kind (the tool scenes, a user's own) subclasses `WorldKind` and calls `register_world`.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from perception.errors import GraspkitError

ROOT = Path(__file__).resolve().parents[1]
CACHE = ROOT / ".cache" / "sim"  # convex decompositions and URDFs, built once per mesh
YCB_MESHES = ROOT / "data" / "ycb_meshes"


class WorldKind:
    """One kind of world. Subclasses set the class attributes and implement `make` and `object_set`."""

    name: str = ""
    hand: str = ""  # the protocol's hand (sim.protocol.hand must match)
    ends_on_empty_view: bool = False  # a round ends when the view shows nothing in the workspace (VGN's crop)
    scenes: tuple = ("pile", "packed", "single")
    source_key: str = "meshes_dir"  # the simulate.py option that names the folder its objects come from

    def check(self, cfg) -> None:
        if cfg.protocol.hand != self.hand:
            raise GraspkitError(f"sim.protocol: world kind '{self.name}' goes with hand '{self.hand}', "
                                f"not '{cfg.protocol.hand}'")

    def make(self, cfg):
        """(world, hand) for one round: a fresh physics server."""
        raise NotImplementedError

    def object_set(self, cfg, scene: str, which: str, meshes_dir: Path | None = None, test_every: int = 4):
        """(assets, names left out) of a job: the train or test objects for the scene type."""
        raise NotImplementedError

    def train_sets(self) -> dict:
        """{set name: assets} of the train objects, for physics labels (sim/labels6d.py)."""
        raise NotImplementedError

    def label(self, scene: str, which: str) -> str:
        return f"{self.name} {which}"

    def rounds(self, asset, task: str) -> bool:
        """Whether an object gets a round for a task (the tool protocol's); every object by default."""
        return True


class YCBObjects(WorldKind):
    name, hand = "ycb", "parallel_jaw"

    def make(self, cfg):
        from sim.gripper import Gripper
        from sim.world import World

        world = World(cfg)
        return world, Gripper(world)

    def object_set(self, cfg, scene, which, meshes_dir=None, test_every=4, names=None):
        from perception.clutter import mesh_split
        from sim.objects import graspable, load_assets

        meshes_dir = Path(meshes_dir or YCB_MESHES)
        found = sorted(p.stem for p in meshes_dir.glob("*.ply"))
        if not found:
            raise GraspkitError(f"no .ply meshes in {meshes_dir}")
        if names is None:
            if which not in ("train", "test"):
                raise GraspkitError(f"meshes must be train or test, not '{which}'")
            names = mesh_split(found, test_every)[which]
        return graspable(load_assets(meshes_dir, list(names), cfg.objects, CACHE), cfg.gripper.max_opening)

    @functools.lru_cache(maxsize=1)
    def train_sets(self) -> dict:
        from sim.config import SimConfig

        return {"ycb": self.object_set(SimConfig(), "single", "train")[0]}


class VGNObjects(WorldKind):
    name, hand = "vgn", "panda"
    ends_on_empty_view = True
    scenes = ("pile", "packed")

    def make(self, cfg):
        from sim.vgn import DATA, PandaHand, VGNWorld

        world = VGNWorld(cfg, DATA / "setup")
        return world, PandaHand(world, DATA / "panda" / "hand.urdf")

    def object_set(self, cfg, scene, which, meshes_dir=None, test_every=4):
        from sim.vgn import DATA, load_urdf_set

        if which not in ("train", "test"):
            raise GraspkitError(f"meshes must be train or test, not '{which}'")
        if scene not in self.scenes:
            raise GraspkitError(f"protocol {cfg.protocol.name} runs packed or pile scenes, not '{scene}' "
                                "(single objects: protocol=strict scene=single)")
        return load_urdf_set(DATA / scene / which), []

    @functools.lru_cache(maxsize=1)
    def train_sets(self) -> dict:
        from sim.vgn import DATA, load_urdf_set

        return {kind: load_urdf_set(DATA / kind / "train") for kind in ("pile", "packed")}

    def label(self, scene, which):
        return f"vgn {scene}/{which}"


class EdgeObjects(VGNObjects):
    """VGN's object sets as the Edge Grasp Network's simulator loads them."""

    name = "edge"
    # simulator/btsim.py Body.from_urdf: changeDynamics(uid, -1, mass=0.5, lateralFriction=1.) on every
    # URDF loaded with table=False: the objects and the Panda hand's base alike
    BODY_MASS = 0.5  # kg
    BODY_FRICTION = 1.0
    # simulation_clutter_bandit.py remove_objects_outside_workspace: `np.any(xyz < 0.0) or
    # np.any(xyz[:2] > self.size)`: no upper bound on z
    CAP_HEIGHT = False

    def make(self, cfg):
        from sim.vgn import DATA, PandaHand, VGNWorld

        world = VGNWorld(cfg, DATA / "setup", body_dynamics={"mass": self.BODY_MASS, "lateralFriction": self.BODY_FRICTION},
                         cap_height=self.CAP_HEIGHT)
        return world, PandaHand(world, DATA / "panda" / "hand.urdf")

    def label(self, scene, which):
        return f"vgn {scene}/{which} (Edge's masses)"


class ToolObjects(WorldKind):
    """Real workshop tools (sim/tools.py), one per round, with their real mass and inertia, under the
    Panda hand; `tools_dir` is the tool set (data/workshop_tools, or any folder in its layout)."""

    name, hand = "tools", "panda"
    scenes = ("tool",)
    source_key = "tools.dir"
    tools_dir: Path = ROOT / "data" / "workshop_tools"

    def make(self, cfg):
        from sim.tools import _tool_world_classes
        from sim.vgn import DATA

        ToolWorld, ToolHand = _tool_world_classes()
        world = ToolWorld(cfg)
        return world, ToolHand(world, DATA / "panda" / "hand.urdf")

    def object_set(self, cfg, scene, which, meshes_dir=None, test_every=4):
        from sim.tools import load_tools

        if scene not in self.scenes:
            raise GraspkitError(f"protocol {cfg.protocol.name} runs tool scenes (scene=tool), not '{scene}'")
        return load_tools(Path(meshes_dir or self.tools_dir), CACHE), []

    def train_sets(self) -> dict:
        from sim.tools import load_tools

        return {"tools": load_tools(self.tools_dir, CACHE)}

    def judge(self, world, outcome, task: str) -> dict:
        from sim.tools import judge

        return judge(next(iter(world.bodies.values())).asset, outcome, task)

    def truth(self, world) -> dict:
        """What the oracle planner may know: the tool's labelled points and their regions, in the world."""
        body = next(iter(world.bodies.values()))
        T = world.pose(body.uid)
        return {"points": body.asset.points @ T[:3, :3].T + T[:3, 3], "regions": body.asset.regions}

    def label(self, scene, which):
        return "workshop tools"

    def rounds(self, asset, task: str) -> bool:
        """Whether a tool has the task's region at all (the measuring tape has no handover region)."""
        from sim.tools import check_task

        return bool((asset.regions == check_task(task)).any())

    def picture(self, world, row: dict, outcome, folder: Path) -> str:
        """The tool's labelled points in its principal plane, coloured by region (use green, handover
        blue, neither grey), the finger contacts drawn, the outcome in the title."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        asset = next(iter(world.bodies.values())).asset
        _, axes = asset.principal()
        uv = (asset.points - asset.centre_of_mass) @ axes[:, :2]  # the plane of the tool's two longest extents (smallest moments)
        colours = np.array([[0.7, 0.7, 0.7], [0.2, 0.7, 0.2], [0.2, 0.4, 0.9]])[asset.regions]
        fig, ax = plt.subplots(figsize=(4, 3))
        ax.scatter(uv[:, 0], uv[:, 1], s=2, c=colours)
        c = np.asarray(outcome.contacts_mesh or [], float).reshape(-1, 3)
        if len(c):
            cuv = (c - asset.centre_of_mass) @ axes[:, :2]
            ax.scatter(cuv[:, 0], cuv[:, 1], s=60, c="k", marker="x")
        verdict = "success" if row.get("success") else ("wrong part" if not row.get("right_part") else "not lifted")
        ax.set_title(f"{asset.name}, {row.get('task')}: {verdict} ({row['outcome']})", fontsize=8)
        ax.set_aspect("equal")
        ax.axis("off")
        name = f"{asset.name}_{row['task']}_{row['round_seed']}_contacts.png"
        fig.savefig(Path(folder) / name, dpi=80, bbox_inches="tight")
        plt.close(fig)
        return name


WORLDS: dict[str, WorldKind] = {}


def register_world(kind: WorldKind) -> WorldKind:
    WORLDS[kind.name] = kind
    return kind


for _kind in (YCBObjects(), VGNObjects(), EdgeObjects(), ToolObjects()):
    register_world(_kind)


def world_kind(cfg_or_name) -> WorldKind:
    """The world kind of a SimConfig (its protocol.objects) or of a name; a typo is a one-line error."""
    name = cfg_or_name if isinstance(cfg_or_name, str) else cfg_or_name.protocol.objects
    if name not in WORLDS:
        raise GraspkitError(f"unknown world kind '{name}' (sim.protocol.objects: {', '.join(WORLDS)})")
    kind = WORLDS[name]
    if not isinstance(cfg_or_name, str):
        kind.check(cfg_or_name)
    return kind


def in_view(points: np.ndarray, workspace: float) -> bool:
    """VGN's and Edge's crop is not empty: a reading in the workspace above the table (x, y within
    2 cm of the workspace's sides, z from 5 mm over the table to 0.25 m)."""
    half = workspace / 2 - 0.02
    ok = (np.abs(points[:, 0]) <= half) & (np.abs(points[:, 1]) <= half) & (points[:, 2] > 0.005) & (points[:, 2] <= 0.25)
    return bool(ok.any())
