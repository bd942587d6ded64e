"""The physics benchmark's settings in one place: world, objects, gripper, camera, execution.

`conf/sim/default.yaml` states every value (masses and friction included) and documents it;
`SimConfig.from_dict` reads that mapping, and an unknown key is a one-line error.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields

from perception.errors import GraspkitError


PROTOCOLS = ("strict", "vgn", "vgn_checked", "edge", "tools")
NOISES = ("auto", "calibrated", "dex", "gaussian", "none")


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
    side_azimuth_deg: float | None = None  # the side view's azimuth; None: random per view (GIGA: -90, fixed)
    side_target_z: float = 0.0  # m: the side view looks at this height over the workspace centre (GIGA: 0.05)
    edge_radius: tuple = (0.6, 0.75)  # the Edge protocol's view: r ~ U(2, 2.5) x the 0.30 m workspace ...
    edge_theta_deg: tuple = (45.0, 60.0)  # ... polar angle ~ U(pi/4, pi/3), azimuth ~ U(0, pi) ...
    edge_target_z: float = 0.20  # ... looking at this height (m) over the workspace centre
    edge_sigma: float = 0.0008  # m: the Edge protocol's Gaussian point noise
    # auto: the view's own (overhead: calibrated, side: dex, edge: gaussian) | calibrated | dex | gaussian | none
    noise: str = "auto"


@dataclass
class ExecutionConfig:
    pregrasp: float = 0.05  # m back along the approach
    lift: float = 0.10  # m
    success_opening: float = 0.1  # the fingers must stay open more than this share of max_opening
    max_failures: int = 2  # a round ends after this many failures in a row (protocol.max_attempts: in all)
    hold_s: float = 2.0  # the tool protocol: the lifted tool is held this long (sim seconds) ...
    tool_rise: float = 0.05  # ... and counts as lifted when its centre of mass rose this far (m)


@dataclass
class ProtocolConfig:
    """Which benchmark the physics reproduces (conf/protocol/*.yaml documents each value)."""

    name: str = "strict"  # strict | vgn | vgn_checked | edge
    # the world kind (sim/worlds.py): ycb: true-scale YCB meshes | vgn: VGN's URDF object sets | edge: the same
    # sets with the Edge simulator's masses and friction
    objects: str = "ycb"
    hand: str = "parallel_jaw"  # parallel_jaw (sim/assets) | panda (VGN's Panda hand URDF)
    allow_contact: bool = False  # contact on the approach: a failure (False) or the hand stops there and closes (True)
    pregrasp_check: str = "real"  # real: collision detection runs first | vacuous: VGN's, contacts read before it runs
    lift: str = "up"  # up: straight up | vgn: back along the approach within 60 deg of straight down, else up
    success: str = "lift_check"  # lift_check: held and the object's lowest point lift_check above the table | vgn
    lift_check: float = 0.02  # m: the lowest point of the held object above the table after the lift
    max_attempts: int | None = 20  # a round's attempts at most (None: VGN's, no cap)
    packed_scale: tuple = (0.7, 0.9)  # vgn objects: each object's scale at load, packed scenes ...
    pile_scale: tuple = (0.8, 1.0)  # ... and pile scenes
    approach: str = "stop"  # Panda hand: stop at the first contact on the approach | drive: on to the grasp pose
    no_grasp_views: int = 1  # a round ends at its n-th view on which the planner finds no grasp (VGN: 1, Edge: 3)
    finger_friction: float | None = None  # Panda hand: the fingers' lateral friction (None: the URDF's)
    finger_spinning_friction: float | None = None  # ... and spinning friction
    gear_force: float = 50.0  # N: the Panda hand's gear constraint that keeps the fingers centred
    view: str | None = None  # the protocol's camera placement (None: the planner's own); simulate.py view= wins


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
    protocol: ProtocolConfig = field(default_factory=ProtocolConfig)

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
            for key in ("base_xyz", "edge_radius", "edge_theta_deg", "packed_scale", "pile_scale"):
                if key in section:
                    section[key] = tuple(float(v) for v in section[key])
            parts[f.name] = f.default_factory().__class__(**section)
        if d:
            raise GraspkitError(f"unknown sim section(s): {', '.join(sorted(d))} (known: {', '.join(f.name for f in fields(cls))})")
        cfg = cls(**parts)
        if cfg.camera.noise not in NOISES:
            raise GraspkitError(f"sim.camera.noise must be {', '.join(NOISES)}, not '{cfg.camera.noise}'")
        p = cfg.protocol
        for key, allowed in (("name", PROTOCOLS), ("hand", ("parallel_jaw", "panda")),
                             ("pregrasp_check", ("real", "vacuous")), ("lift", ("up", "vgn")),
                             ("success", ("lift_check", "vgn")), ("approach", ("stop", "drive"))):
            if getattr(p, key) not in allowed:
                raise GraspkitError(f"sim.protocol.{key} must be {' or '.join(allowed)}, not '{getattr(p, key)}'")
        if p.no_grasp_views < 1:
            raise GraspkitError(f"sim.protocol.no_grasp_views must be 1 or more, not {p.no_grasp_views}")
        return cfg  # the world kind (protocol.objects) and its hand are checked by sim.worlds.world_kind

    def as_dict(self) -> dict:
        return asdict(self)
