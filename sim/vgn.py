"""VGN / GIGA's clutter-removal world and grasp execution, as their code runs it
(UT-Austin-RPL/GIGA `src/vgn/simulation.py`, a fork of VGN's first release), in graspkit's frame.

graspkit's frame: the table top is z = 0 and the workspace square is centred on the origin. VGN's
frame has its workspace cube [0, 0.3]^3 with the table top at z = 0.05 (the finger depth): a point
x in graspkit's frame is x + `VGN_ORIGIN` in VGN's. Every VGN constant below is converted by it.

- Objects: VGN's URDFs (data/vgn_objects), loaded as they are (masses, friction, convex collision
  meshes), scaled at load by U(0.8, 1.0) in pile scenes and U(0.7, 0.9) in packed ones.
- pile: the drop box (box.urdf at scale 1.3); each object at a uniformly random rotation dropped
  from 0.2 m at x, y ~ U(0.1, 0.2) (VGN's frame), up to 1 s to rest after each; the box removed.
- packed: up to 12 tries: a random object upright at a random yaw, x, y ~ U(0.08, 0.22), its
  centre of mass at half its AABB height + 2 mm; one step; touching anything: removed (and the
  state restored), else kept.
- Rest: 60 steps at a time until no body moves faster than 0.01 (linear and angular together) or a
  timeout; bodies whose base leaves the workspace cube are removed, and the wait repeats.
- The hand: VGN's Panda hand URDF, loaded for each grasp at the pre-grasp pose (5 cm back along
  the approach) and removed after it, moved by a fixed constraint in 2 mm steps at 0.1 m/s, its
  fingers coupled by a gear constraint.

A graspkit `Grasp` is the middle of the finger pads (sim/gripper.py's TCP, 8.34 cm from the
flange, x the closing direction); VGN's TCP is 6.2 cm from the flange (2.2 cm past the hand's
centre of mass) and closes along its y axis. `PandaHand` converts between the two.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from perception.errors import GraspkitError
from sim.config import SimConfig
from sim.gripper import APPROACH_COLLISION, EMPTY, NOT_LIFTED, PREGRASP_COLLISION, SLIPPED, SUCCESS, Outcome
from sim.world import Body, SceneInfo, World, matrix_to_quat, quat_to_matrix

DATA = Path(__file__).resolve().parents[1] / "data" / "vgn_objects"  # VGN's object sets, setup and hand (PROVENANCE.md)
VGN_ORIGIN = np.array([0.15, 0.15, 0.05])  # VGN's frame = graspkit's + this
VGN_SIZE = 0.30  # VGN's workspace cube side (6 x the finger depth)
FINGER_DEPTH = 0.05
MAX_OPENING = 0.08
FLANGE_TO_GRASP = 0.0834  # graspkit's grasp point (sim/config.py GripperConfig.tcp_offset)
FLANGE_TO_VGN_TCP = 0.062  # the hand's centre of mass (0.04) + VGN's T_body_tcp (0.022)
COM_TO_VGN_TCP = 0.022
# graspkit's closing axis x is the Panda's y: R_panda = R_grasp @ R_Z_MINUS_90
R_Z_MINUS_90 = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


@dataclass
class UrdfAsset:
    """One of VGN's objects: its URDF and the visual mesh the camera sees (unscaled, link frame)."""

    name: str
    urdf: Path
    vertices: np.ndarray
    triangles: np.ndarray
    centre_of_mass: np.ndarray  # the URDFs carry no inertial origin: the link frame


def _mesh_of(urdf: Path) -> Path:
    import xml.etree.ElementTree as ET

    try:
        root = ET.parse(urdf).getroot()
    except ET.ParseError as exc:
        raise GraspkitError(f"{urdf}: not a readable URDF ({exc})") from None
    mesh = root.find("./link/visual/geometry/mesh")
    if mesh is None or not mesh.get("filename"):
        raise GraspkitError(f"{urdf}: no visual mesh")
    return urdf.parent / mesh.get("filename")


def load_urdf_set(folder: Path) -> dict[str, UrdfAsset]:
    """Every object URDF in `folder` (one of data/vgn_objects' packed/ or pile/ train or test)."""
    from perception.render import load_mesh

    folder = Path(folder)
    urdfs = sorted(folder.glob("*.urdf"))
    if not urdfs:
        raise GraspkitError(f"no object URDFs in {folder}")
    out = {}
    for u in urdfs:
        mesh = load_mesh(_mesh_of(u))
        out[u.stem] = UrdfAsset(u.stem, u, np.asarray(mesh.vertices, np.float64), np.asarray(mesh.triangles, np.int32),
                                np.zeros(3))
    return out


class VGNWorld(World):
    """The world of VGN's clutter removal (module docstring), in graspkit's frame."""

    def __init__(self, cfg: SimConfig, setup_dir: Path, body_dynamics: dict | None = None, cap_height: bool = True):
        self.setup_dir = Path(setup_dir)
        self.body_dynamics = dict(body_dynamics or {})  # changeDynamics of every loaded body's base (Edge's world)
        self.cap_height = cap_height  # bodies above the workspace cube are removed (VGN) or kept (Edge)
        super().__init__(cfg)

    def _make_table(self) -> int:  # plane.urdf at VGN's (0.15, 0.15, 0.05), scale 0.6: its top at z = 0
        return self.p.loadURDF(str(self.setup_dir / "plane.urdf"), [0.0, 0.0, 0.0], globalScaling=0.6)

    def load(self, asset: UrdfAsset, position, quat, scale: float) -> Body:
        uid = self.p.loadURDF(str(asset.urdf), list(map(float, position)), list(map(float, quat)), globalScaling=float(scale))
        if self.body_dynamics:
            self.p.changeDynamics(uid, -1, **self.body_dynamics)
        body = Body(uid, asset.name, asset, float(scale))
        self.bodies[uid] = body
        return body

    # ------------------------------------------------------------------ VGN's waits
    def wait_for_rest(self, timeout: float = 2.0, tol: float = 0.01) -> None:
        end = self.time + timeout
        resting = False
        while not resting and self.time < end:
            self.step(60)
            resting = all(np.linalg.norm(self.p.getBaseVelocity(uid)) <= tol for uid in self.bodies)

    def outside(self, uid: int) -> bool:
        xyz = np.asarray(self.p.getBasePositionAndOrientation(uid)[0]) + VGN_ORIGIN
        return bool(np.any(xyz < 0.0) or np.any(xyz[:3 if self.cap_height else 2] > VGN_SIZE))

    def remove_and_wait(self) -> list[str]:
        gone = []
        while True:
            self.wait_for_rest()
            out = [uid for uid in self.bodies if self.outside(uid)]
            if not out:
                return gone
            for uid in out:
                gone.append(self.bodies[uid].name)
                self.remove(uid)

    # the protocol's calls
    def settle(self, max_s: float | None = None) -> None:
        self.wait_for_rest()

    def remove_outside(self) -> list[str]:
        return self.remove_and_wait()

    # ------------------------------------------------------------------ VGN's scenes
    def generate(self, kind: str, assets: dict, n_objects: int, seed: int, tries: int = 12) -> SceneInfo:
        from scipy.spatial.transform import Rotation

        rng = np.random.RandomState(seed % (2 ** 32))
        names = sorted(assets)
        if not names:
            raise GraspkitError("no objects to place (the object set is empty)")
        pr = self.cfg.protocol
        if kind == "pile":
            box = self.p.loadURDF(str(self.setup_dir / "box.urdf"), (np.r_[0.02, 0.02, 0.05] - VGN_ORIGIN).tolist(),
                                  globalScaling=1.3)
            for name in rng.choice(names, size=n_objects):
                quat = Rotation.random(random_state=rng).as_quat()
                xy = rng.uniform(VGN_SIZE / 3, 2 * VGN_SIZE / 3, 2)
                position = np.r_[xy, 0.05 + 0.2] - VGN_ORIGIN
                self.load(assets[name], position, quat, rng.uniform(*pr.pile_scale))
                self.wait_for_rest(timeout=1.0)
            self.p.removeBody(box)
            removed = self.remove_and_wait()
            return SceneInfo("pile", seed, [b.name for b in self.bodies.values()], n_objects, removed)
        if kind == "packed":
            attempts, removed = 0, []
            while len(self.bodies) < n_objects and attempts < tries:
                state = self.p.saveState()
                name = rng.choice(names)
                x, y = rng.uniform(0.08, 0.22), rng.uniform(0.08, 0.22)
                angle = rng.uniform(0.0, 2.0 * np.pi)
                quat = Rotation.from_rotvec(angle * np.r_[0.0, 0.0, 1.0]).as_quat()
                body = self.load(assets[name], np.r_[x, y, 1.0] - VGN_ORIGIN, quat, rng.uniform(*pr.packed_scale))
                lower, upper = self.p.getAABB(body.uid)
                z = 0.05 + 0.5 * (upper[2] - lower[2]) + 0.002
                self.p.resetBasePositionAndOrientation(body.uid, (np.r_[x, y, z] - VGN_ORIGIN).tolist(), quat.tolist())
                self.step()
                if self.p.getContactPoints(body.uid):
                    self.remove(body.uid)
                    self.p.restoreState(stateId=state)
                else:
                    removed += self.remove_and_wait()
                self.p.removeState(state)
                attempts += 1
            return SceneInfo("packed", seed, [b.name for b in self.bodies.values()], attempts, removed)
        raise GraspkitError(f"unknown scene type '{kind}' under VGN's protocol (pile or packed)")


def to_vgn_tcp(T_world_grasp: np.ndarray) -> np.ndarray:
    """VGN's TCP pose (y closing, z approach) of a graspkit grasp (x closing, the pad middle)."""
    T = np.asarray(T_world_grasp, float).copy()
    out = np.eye(4)
    out[:3, :3] = T[:3, :3] @ R_Z_MINUS_90
    out[:3, 3] = T[:3, 3] - (FLANGE_TO_GRASP - FLANGE_TO_VGN_TCP) * T[:3, 2]
    return out


class PandaHand:
    """VGN's Panda hand and its `execute_grasp` (module docstring), with the protocol's switches:
    `allow_contact`, `approach` (stop at a contact or drive on: Edge's `execute_grasp_quick`),
    `pregrasp_check` (vacuous or real), `success` (vgn or lift_check), the fingers' friction and
    the gear constraint's force."""

    def __init__(self, world: World, urdf: Path):
        self.world = world
        self.urdf = Path(urdf)
        self.uid = None

    # ------------------------------------------------------------------ VGN's Gripper
    def _body_pose(self, T_world_tcp: np.ndarray) -> tuple[list, list]:
        p = T_world_tcp[:3, 3] - COM_TO_VGN_TCP * T_world_tcp[:3, 2]
        return p.tolist(), matrix_to_quat(T_world_tcp[:3, :3])

    def reset(self, T_world_tcp: np.ndarray) -> None:
        p = self.world.p
        pos, quat = self._body_pose(T_world_tcp)
        pr = self.world.cfg.protocol
        self.uid = p.loadURDF(str(self.urdf), pos, quat)
        if getattr(self.world, "body_dynamics", None):  # Edge's world loads the hand as it loads any object
            p.changeDynamics(self.uid, -1, **self.world.body_dynamics)
        finger = {k: v for k, v in (("lateralFriction", pr.finger_friction),
                                    ("spinningFriction", pr.finger_spinning_friction)) if v is not None}
        for j in (0, 1) if finger else ():
            p.changeDynamics(self.uid, j, **finger)
        p.resetBasePositionAndOrientation(self.uid, pos, quat)  # the centre of mass, not the URDF link
        self.constraint = p.createConstraint(self.uid, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], pos, [0, 0, 0, 1],
                                             quat)
        p.changeConstraint(self.constraint, pos, quat, maxForce=300)
        self.gear = p.createConstraint(self.uid, 0, self.uid, 1, p.JOINT_GEAR, [1.0, 0.0, 0.0], [0, 0, 0], [0, 0, 0])
        p.changeConstraint(self.gear, gearRatio=-1, erp=0.1, maxForce=float(pr.gear_force))
        self.effort = [p.getJointInfo(self.uid, j)[10] for j in (0, 1)]
        for j in (0, 1):
            p.resetJointState(self.uid, j, 0.5 * MAX_OPENING)
            p.setJointMotorControl2(self.uid, j, p.POSITION_CONTROL, targetPosition=0.5 * MAX_OPENING, force=self.effort[j])

    def tcp(self) -> np.ndarray:
        pos, quat = self.world.p.getBasePositionAndOrientation(self.uid)
        T = np.eye(4)
        T[:3, :3] = quat_to_matrix(quat)
        T[:3, 3] = np.asarray(pos) + COM_TO_VGN_TCP * T[:3, 2]
        return T

    def contacts(self) -> list:
        return self.world.p.getContactPoints(bodyA=self.uid)

    def move_tcp_xyz(self, target: np.ndarray, abort_on_contact: bool, eef_step: float = 0.002, vel: float = 0.10) -> int:
        p, w = self.world.p, self.world
        T = self.tcp()
        start = T[:3, 3].copy()
        diff = target[:3, 3] - start
        n = int(np.linalg.norm(diff) / eef_step)
        if n == 0:
            return 0
        step = diff / n
        per = int((np.linalg.norm(step) / vel) / w.cfg.world.time_step)
        quat = matrix_to_quat(T[:3, :3])
        for k in range(1, n + 1):
            body = start + k * step - COM_TO_VGN_TCP * T[:3, 2]
            p.changeConstraint(self.constraint, body.tolist(), quat, maxForce=300)
            w.step(per)
            if abort_on_contact and self.contacts():
                return k * per
        return n * per

    def move(self, width: float) -> int:
        p = self.world.p
        for j in (0, 1):
            p.setJointMotorControl2(self.uid, j, p.POSITION_CONTROL, targetPosition=0.5 * width, force=self.effort[j])
        n = int(0.5 / self.world.cfg.world.time_step)
        self.world.step(n)
        return n

    def read(self) -> float:
        return float(sum(self.world.p.getJointState(self.uid, j)[0] for j in (0, 1)))

    def remove(self) -> None:
        if self.uid is not None:
            self.world.p.removeBody(self.uid)
            self.uid = None

    # ------------------------------------------------------------------ one grasp
    def execute(self, T_world_grasp: np.ndarray, opening: float | None = None, remove: bool = True,
                on_phase=None) -> Outcome:
        """VGN's execute_grasp; `opening` is ignored (the hand opens fully, as VGN's). `on_phase(name)`
        is called at the pre-grasp, after the approach, the closing and the lift."""
        pr = self.world.cfg.protocol
        phase = on_phase or (lambda name: None)
        T = to_vgn_tcp(T_world_grasp)
        approach = T[:3, 2]
        pre = T.copy()
        pre[:3, 3] = T[:3, 3] - 0.05 * approach
        retreat = T.copy()
        if pr.lift == "vgn" and np.arccos(np.clip(approach @ [0, 0, -1.0], -1, 1)) <= np.pi / 3:
            retreat[:3, 3] = T[:3, 3] - 0.1 * approach
        else:  # a side grasp (or protocol lift: up): 10 cm up along world z
            retreat[:3, 3] = T[:3, 3] + [0, 0, 0.1]
        self.reset(pre)
        steps = 0
        phase("pre-grasp")
        try:
            if pr.pregrasp_check == "real":
                self.world.p.performCollisionDetection()
            if self.contacts():  # vacuous: no collision detection has run since the hand was loaded
                return Outcome(PREGRASP_COLLISION)
            steps += self.move_tcp_xyz(T, abort_on_contact=pr.approach == "stop")
            phase("approach")
            touched = self.contacts()
            if touched and not pr.allow_contact:
                return Outcome(APPROACH_COLLISION, self._name(touched), steps=steps)
            contact_on_approach = bool(touched)
            steps += self.move(0.0)
            phase("close")
            held = self._held()
            steps += self.move_tcp_xyz(retreat, abort_on_contact=False)
            phase("lift")
            width = self.read()
            contacts = self.contacts()
            open_enough = width > 0.1 * MAX_OPENING
            if not (contacts and open_enough):
                cause = EMPTY if (not open_enough or not held) else SLIPPED
                return Outcome(cause, self._name([c[2] for c in contacts]) or self._name(held), width, steps,
                               contact_on_approach=contact_on_approach)
            objects = [c[2] for c in contacts if c[2] in self.world.bodies]
            uid = max(set(objects), key=lambda u: self.world.lowest_point(u)) if objects else None
            lowest = None if uid is None else self.world.lowest_point(uid)
            lifted = lowest is not None and lowest >= pr.lift_check
            name = None if uid is None else self.world.bodies[uid].name
            if pr.success == "lift_check" and not lifted:
                return Outcome(NOT_LIFTED, name, width, steps, lowest_m=lowest, lift_check=False,
                               contact_on_approach=contact_on_approach)
            if remove and uid is not None:  # VGN removes contacts[0].bodyB; the table is never removed here
                self.world.remove(uid)
            return Outcome(SUCCESS, name, width, steps, lowest_m=lowest, lift_check=lifted,
                           contact_on_approach=contact_on_approach)
        finally:
            self.remove()

    def _held(self) -> list[int]:
        return sorted({c[2] for c in self.contacts() if c[2] in self.world.bodies})

    def _name(self, uids) -> str | None:
        for u in uids:
            if u in self.world.bodies:
                return self.world.bodies[u].name
        return None
