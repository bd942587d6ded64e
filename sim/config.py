"""The physics benchmark's settings in one place: world, objects, gripper, camera, execution.

`conf/sim/default.yaml` states every value (masses and friction included) and documents it;
`SimConfig.from_dict` reads that mapping, and an unknown key is a one-line error.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields

from perception.errors import GraspkitError


@dataclass
class WorldConfig:
    time_step: float = 1.0 / 240.0  # s, as VGN
    solver_iterations: int = 150  # as VGN
    workspace: float = 0.30  # m, the square workspace's side, centred on the world origin, on the table
    table_friction: float = 0.6
    box_side: float = 0.20  # pile scenes: the drop box's inner side (m), removed once the objects rest
    drop_height: float = 0.20  # pile scenes: objects are dropped from this height above the table
    settle_s: float = 3.0  # at most this long waiting for a scene to come to rest (sim seconds)
    rest_speed: float = 0.01  # m/s (and rad/s): below this every object is at rest


@dataclass
class ObjectConfig:
    density: float = 400.0  # kg/m^3 of the convex decomposition's volume
    min_mass: float = 0.02  # kg
    max_mass: float = 0.8  # kg
    lateral_friction: float = 0.8
    spinning_friction: float = 0.002
    rolling_friction: float = 0.0005
    vhacd_resolution: int = 100000  # voxels of PyBullet's V-HACD convex decomposition


@dataclass
class GripperConfig:
    max_opening: float = 0.08  # m (Franka hand)
    finger_length: float = 0.05  # m
    tcp_offset: float = 0.0834  # m from the flange to the middle of the finger pads (the grasp point)
    finger_force: float = 20.0  # N per finger when closing
    finger_friction: float = 1.0
    move_force: float = 300.0  # N: the constraint that moves the floating hand
    speed: float = 0.1  # m/s for the approach and the lift


@dataclass
class CameraConfig:
    width: int = 640
    height: int = 480
    fx: float = 540.0  # VGN's intrinsics
    fy: float = 540.0
    overhead_height: float = 0.6  # m above the table, looking straight down at the workspace centre
    side_theta_deg: float = 60.0  # GIGA's side view: polar angle from the vertical (pi/3)
    side_radius: float = 0.6  # m from the workspace centre (2 x the workspace, as GIGA)
    noise: str = "calibrated"  # calibrated (perception/render.py's measured model) | dex (GIGA's) | none


@dataclass
class ExecutionConfig:
    pregrasp: float = 0.05  # m back along the approach
    lift: float = 0.10  # m
    success_opening: float = 0.1  # the fingers must stay open more than this share of max_opening
    max_failures: int = 2  # a round ends after this many failures in a row
    max_attempts: int = 20  # and after this many attempts in all


@dataclass
class TopDownConfig:
    """How the top-down planners' image grasps become executed grasps (graspkit/tasks/sim/planners.py)."""

    grasp_depth: float = 0.005  # m below the highest point under the open fingers
    table_clearance: float = 0.005  # m kept between the fingertips and the table
    collision_check: bool = True  # rank last the grasps whose open fingers or palm would land on the depth cloud


@dataclass
class ArmConfig:
    """The scene paper's PUMA560 beside the table, for the reach filter (perception/puma560.py)."""

    base_xyz: tuple = (-0.55, 0.0, -0.35)  # m: the arm's base frame in the world (table top z = 0)
    base_yaw_deg: float = 0.0  # rotation of the base about the world z axis
    flange_offset: float = 0.05625  # m: wrist centre to the tool flange

    def T_world_base(self):
        import numpy as np

        c, s = np.cos(np.radians(self.base_yaw_deg)), np.sin(np.radians(self.base_yaw_deg))
        T = np.eye(4)
        T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
        T[:3, 3] = self.base_xyz
        return T


@dataclass
class SimConfig:
    world: WorldConfig = field(default_factory=WorldConfig)
    objects: ObjectConfig = field(default_factory=ObjectConfig)
    gripper: GripperConfig = field(default_factory=GripperConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    execution: ExecutionConfig = field(default_factory=ExecutionConfig)
    arm: ArmConfig = field(default_factory=ArmConfig)
    top_down: TopDownConfig = field(default_factory=TopDownConfig)

    @classmethod
    def from_dict(cls, d: dict | None) -> "SimConfig":
        d = dict(d or {})
        parts = {}
        for f in fields(cls):
            section = dict(d.pop(f.name, None) or {})
            known = {g.name for g in fields(f.default_factory())}
            unknown = sorted(set(section) - known)
            if unknown:
                raise GraspkitError(f"unknown sim.{f.name} setting(s): {', '.join(unknown)} (known: {', '.join(sorted(known))})")
            if "base_xyz" in section:
                section["base_xyz"] = tuple(float(v) for v in section["base_xyz"])
            parts[f.name] = f.default_factory().__class__(**section)
        if d:
            raise GraspkitError(f"unknown sim section(s): {', '.join(sorted(d))} (known: world, objects, gripper, camera, execution, arm, top_down)")
        cfg = cls(**parts)
        if cfg.camera.noise not in ("calibrated", "dex", "none"):
            raise GraspkitError(f"sim.camera.noise must be calibrated, dex or none, not '{cfg.camera.noise}'")
        return cfg

    def as_dict(self) -> dict:
        return asdict(self)
