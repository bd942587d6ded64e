"""The scene paper's arm: a PUMA560 joint solution for a gripper pose, from the Robotics
Toolbox's Puma560 model (standard DH, Corke) and its analytic inverse kinematics.

The pose is the grasp frame of `perception.grasp_pose.robot_grasp` (z approach, x closing) in
the arm's base frame. The tool transform runs from the wrist centre (the DH model's last
frame) through the flange (`flange_offset`) to the grasp point (`tcp_offset`, the gripper's
finger-pad middle), along the approach. All eight analytic configurations (left/right arm,
elbow up/down, wrist flip or not) are tried, each joint wrapped by +-360 deg into its limits;
the first that stays within every joint limit is the answer.
"""

from __future__ import annotations

import functools
import itertools

import numpy as np

FLANGE_OFFSET = 0.05625  # m, PUMA560 wrist centre to tool flange
TCP_OFFSET = 0.0834  # m, flange to the finger-pad middle of a Franka-hand-sized gripper


@functools.lru_cache(maxsize=8)
def _robot(tool_length: float):
    import roboticstoolbox as rtb
    from spatialmath import SE3

    robot = rtb.models.DH.Puma560()
    robot.tool = SE3(0, 0, tool_length)
    return robot


def _wrap_into_limits(q: np.ndarray, qlim: np.ndarray) -> np.ndarray | None:
    out = np.empty_like(q)
    for j, v in enumerate(q):
        for cand in (v, v - 2 * np.pi, v + 2 * np.pi):
            if qlim[0, j] - 1e-9 <= cand <= qlim[1, j] + 1e-9:
                out[j] = cand
                break
        else:
            return None
    return out


def solve(T_base_grasp, flange_offset: float = FLANGE_OFFSET, tcp_offset: float = TCP_OFFSET) -> dict:
    """{"reachable": bool, "joints_deg": [6] or None, "configuration": e.g. "lun" or None}."""
    robot = _robot(round(float(flange_offset + tcp_offset), 6))
    T = np.asarray(T_base_grasp, float)
    for arm, elbow, wrist in itertools.product("lr", "ud", "nf"):
        config = arm + elbow + wrist
        sol = robot.ikine_a(T, config=config)
        if not sol.success or not np.isfinite(sol.q).all():
            continue
        q = _wrap_into_limits(np.asarray(sol.q, float), robot.qlim)
        if q is None:
            continue
        if np.abs(robot.fkine(q).A - T).max() > 1e-6:  # analytic branches can miss an unreachable pose
            continue
        return {"reachable": True, "joints_deg": [round(float(v), 3) for v in np.degrees(q)], "configuration": config}
    return {"reachable": False, "joints_deg": None, "configuration": None}


class Puma560Reach:
    """Reachability of world-frame grasp poses for an arm whose base sits at `T_world_base`."""

    def __init__(self, T_world_base, flange_offset: float = FLANGE_OFFSET, tcp_offset: float = TCP_OFFSET):
        self.T_base_world = np.linalg.inv(np.asarray(T_world_base, float))
        self.flange_offset, self.tcp_offset = flange_offset, tcp_offset

    def solve(self, T_world_grasp) -> dict:
        return solve(self.T_base_world @ np.asarray(T_world_grasp, float), self.flange_offset, self.tcp_offset)

    def __call__(self, T_world_grasp) -> bool:
        return self.solve(T_world_grasp)["reachable"]


def describe(solution: dict) -> str:
    """One line for predict's text output."""
    if not solution["reachable"]:
        return "PUMA560: out of reach (no joint solution within the limits)"
    return "PUMA560 joints (" + ", ".join(f"{q:.1f}" for q in solution["joints_deg"]) + f") deg, {solution['configuration']}"
