"""The floating parallel-jaw gripper (`assets/parallel_jaw.urdf`, the Franka hand's geometry),
moved by a fixed constraint, and VGN's open-loop grasp execution.

Grasp frame (as `perception.grasp_pose.robot_grasp`): origin = the grasp point (the middle of
the finger pads), z = approach (towards the object), x = closing direction.

Execution: the open hand appears at the pre-grasp pose, `pregrasp` back along the approach
(contact there: *pre-grasp collision*); it moves in a straight line to the grasp (contact on
the way: *approach collision*); the fingers close with `finger_force`; if they close to less
than `success_opening` of the opening nothing is held (*nothing between the fingers*); the
hand lifts `lift` straight up; still holding means the object is in contact with a finger and
the opening stays above that share (else *slipped during the lift*), and the lift check: the
object's lowest point at least `protocol.lift_check` above the table (else *not lifted*: it
pivoted on the table between the fingers or slid through them).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sim.world import World, matrix_to_quat

URDF = Path(__file__).parent / "assets" / "parallel_jaw.urdf"
# the URDF's collision boxes, link -> (size, centre in the link frame), for pictures
HAND_BOXES = {-1: ((0.20, 0.06, 0.05), (0, 0, 0.025)), 0: ((0.012, 0.02, 0.05), (0.006, 0, 0.025)),
              1: ((0.012, 0.02, 0.05), (-0.006, 0, 0.025))}

# an attempt's outcome: (success, cause)
SUCCESS = "success"
NO_GRASP = "no grasp"
PREGRASP_COLLISION = "pre-grasp collision"
APPROACH_COLLISION = "approach collision"
EMPTY = "nothing between the fingers"
SLIPPED = "slipped during the lift"
UNREACHABLE = "out of the arm's reach"
NOT_LIFTED = "not lifted 2 cm (pivoted or slid)"
EMPTY_VIEW = "nothing in view"
CAUSES = (SUCCESS, NO_GRASP, PREGRASP_COLLISION, APPROACH_COLLISION, EMPTY, SLIPPED, NOT_LIFTED, UNREACHABLE, EMPTY_VIEW)


@dataclass
class Outcome:
    cause: str
    object: str | None = None  # the object lifted (success) or last touched
    opening: float | None = None  # m, after closing
    steps: int = 0
    lowest_m: float | None = None  # the held object's lowest point above the table after the lift
    lift_check: bool | None = None  # whether that is at least protocol.lift_check (None: nothing held)
    contact_on_approach: bool | None = None  # where contact is allowed: whether the hand stopped at one
    contacts_mesh: list | None = None  # the tool protocol: the finger contacts after closing, in the tool's mesh frame (m)
    com_rise: float | None = None  # the tool protocol: how far the held body's centre of mass rose (m), after the hold

    @property
    def success(self) -> bool:
        return self.cause == SUCCESS


def translate(T: np.ndarray, d) -> np.ndarray:
    out = T.copy()
    out[:3, 3] = T[:3, 3] + np.asarray(d, float)
    return out


class Gripper:
    def __init__(self, world: World):
        self.world = world
        self.cfg = world.cfg.gripper
        p = world.p
        self.uid = p.loadURDF(str(URDF), [0, 0, 2.0], useFixedBase=False)
        self.fingers = [0, 1]
        for link in (-1, 0, 1):
            p.changeDynamics(self.uid, link, lateralFriction=self.cfg.finger_friction, spinningFriction=0.002)
        # the TCP in the palm frame
        self.T_palm_tcp = np.eye(4)
        self.T_palm_tcp[2, 3] = self.cfg.tcp_offset
        self.constraint = p.createConstraint(self.uid, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], [0, 0, 2.0])
        self.park()

    # ------------------------------------------------------------------ state
    def _palm(self, T_world_tcp: np.ndarray) -> tuple[list, list]:
        T = T_world_tcp @ np.linalg.inv(self.T_palm_tcp)
        return T[:3, 3].tolist(), matrix_to_quat(T[:3, :3])

    def park(self) -> None:
        """Out of the scene (1 m above the table), open."""
        T = np.eye(4)
        T[2, 3] = 1.0
        self.reset(T)

    def reset(self, T_world_tcp: np.ndarray, opening: float | None = None) -> None:
        p = self.world.p
        half = (self.cfg.max_opening if opening is None else opening) / 2
        pos, quat = self._palm(T_world_tcp)
        p.resetBasePositionAndOrientation(self.uid, pos, quat)
        p.resetBaseVelocity(self.uid, [0, 0, 0], [0, 0, 0])
        for j in self.fingers:
            p.resetJointState(self.uid, j, half)
            p.setJointMotorControl2(self.uid, j, p.POSITION_CONTROL, targetPosition=half, force=self.cfg.finger_force)
        p.changeConstraint(self.constraint, pos, quat, maxForce=self.cfg.move_force)

    def opening(self) -> float:
        return float(sum(self.world.p.getJointState(self.uid, j)[0] for j in self.fingers))

    def touching(self) -> set[int]:
        """Bodies (objects or the table) in contact with the hand."""
        return {c[2] for c in self.world.contacts(self.uid) if c[2] != self.uid}

    def finger_contacts(self) -> set[int]:
        return {c[2] for c in self.world.contacts(self.uid) if c[3] in self.fingers and c[2] in self.world.bodies}

    # ------------------------------------------------------------------ motion
    def move_linear(self, T_target: np.ndarray, abort_on_contact: bool) -> tuple[bool, int]:
        """Move the TCP to `T_target` in a straight line at `speed`; (contact happened, steps)."""
        p, w = self.world.p, self.world
        pos0 = np.asarray(p.getBasePositionAndOrientation(self.uid)[0])
        pos1, quat = self._palm(T_target)
        n = max(int(np.ceil(np.linalg.norm(np.asarray(pos1) - pos0) / (self.cfg.speed * w.cfg.world.time_step))), 1)
        for k in range(1, n + 1):
            target = pos0 + (np.asarray(pos1) - pos0) * k / n
            p.changeConstraint(self.constraint, target.tolist(), quat, maxForce=self.cfg.move_force)
            w.step()
            if abort_on_contact and k % 4 == 0 and self.touching():
                return True, k
        extra = int(0.05 / w.cfg.world.time_step)  # let the hand catch up with the constraint
        w.step(extra)
        return (abort_on_contact and bool(self.touching())), n + extra

    def close(self) -> int:
        p, w = self.world.p, self.world
        for j in self.fingers:
            p.setJointMotorControl2(self.uid, j, p.POSITION_CONTROL, targetPosition=0.0, force=self.cfg.finger_force)
        steps = int(0.5 / w.cfg.world.time_step)
        w.step(steps)
        return steps

    # ------------------------------------------------------------------ a grasp
    def execute(self, T_world_grasp: np.ndarray, opening: float | None = None, on_phase=None,
                remove: bool = True) -> Outcome:
        """One grasp, as VGN executes it (module docstring). The hand is parked afterwards.
        `on_phase(name)` is called at the pre-grasp, after the approach, the closing and the lift.
        A lifted object leaves the world unless `remove` is false (labelling restores the scene)."""
        ex = self.world.cfg.execution
        phase = on_phase or (lambda name: None)
        T = np.asarray(T_world_grasp, float)
        approach = T[:3, 2] / np.linalg.norm(T[:3, 2])
        T_pre = translate(T, -ex.pregrasp * approach)
        self.reset(T_pre, self.cfg.max_opening)
        steps = 0
        phase("pre-grasp")
        if self.touching():
            self.park()
            return Outcome(PREGRASP_COLLISION)
        hit, n = self.move_linear(T, abort_on_contact=True)
        steps += n
        phase("approach")
        if hit:
            touched = sorted(self.touching())
            self.park()
            return Outcome(APPROACH_COLLISION, self._name(touched), steps=steps)
        steps += self.close()
        phase("close")
        width = self.opening()
        if width <= ex.success_opening * self.cfg.max_opening:
            self.park()
            return Outcome(EMPTY, opening=width, steps=steps)
        held = self.finger_contacts()
        T_lift = translate(T, [0, 0, ex.lift])
        T_lift[:3, 3] = self._tcp()[:3, 3] + [0, 0, ex.lift]
        _, n = self.move_linear(T_lift, abort_on_contact=False)
        steps += n
        phase("lift")
        width = self.opening()
        held_after = self.finger_contacts() & held if held else self.finger_contacts()
        if width > ex.success_opening * self.cfg.max_opening and held_after:
            uid = max(held_after, key=self.world.lowest_point)
            name = self.world.bodies[uid].name
            lowest = self.world.lowest_point(uid)
            lifted = lowest >= self.world.cfg.protocol.lift_check
            self.park()
            if not lifted and self.world.cfg.protocol.success == "lift_check":
                return Outcome(NOT_LIFTED, name, width, steps, lowest_m=lowest, lift_check=False)
            if remove:
                self.world.remove(uid)
            return Outcome(SUCCESS, name, width, steps, lowest_m=lowest, lift_check=lifted)
        self.park()
        return Outcome(SLIPPED if held else EMPTY, self._name(sorted(held)), width, steps)

    def meshes(self) -> list[tuple[int, str, np.ndarray, np.ndarray]]:
        """The hand's boxes at their poses, as World.posed_meshes gives objects (for pictures of
        an execution; the benchmark's observations never show the hand: it is parked outside)."""
        from perception.clutter import _box
        from sim.world import quat_to_matrix

        p = self.world.p
        out = []
        for link, (size, centre) in HAND_BOXES.items():
            if link == -1:
                pos, quat = p.getBasePositionAndOrientation(self.uid)
            else:
                state = p.getLinkState(self.uid, link)
                pos, quat = state[4], state[5]  # the URDF link frame (0, 1: the inertial frame)
            half = np.asarray(size) / 2
            v, f = _box(np.asarray(centre) - half, np.asarray(centre) + half)
            R = quat_to_matrix(quat)
            out.append((-2 - link, "gripper", v @ R.T + np.asarray(pos), f))
        return out

    def _tcp(self) -> np.ndarray:
        from sim.world import quat_to_matrix

        pos, quat = self.world.p.getBasePositionAndOrientation(self.uid)
        T = np.eye(4)
        T[:3, :3] = quat_to_matrix(quat)
        T[:3, 3] = pos
        return T @ self.T_palm_tcp

    def _name(self, uids) -> str | None:
        for u in uids:
            if u in self.world.bodies:
                return self.world.bodies[u].name
        return None
