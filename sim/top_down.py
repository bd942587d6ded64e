"""Top-down grasps from image grasps, as every planner of the physics benchmark makes them
(graspkit/tasks/sim/planners.py) and as the grasp-label generator samples them (sim/labels.py):
straight down, the closing direction horizontal, the depth from the cloud under the fingers, and
one collision check of the open hand against the depth cloud."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.types import Grasp, SensorInput, valid_points, world_cloud  # noqa: F401  (planners import these from here)


@dataclass
class TopDown:
    """How a planner's image grasp becomes a 6-DoF top-down grasp: straight down (world -z), the
    closing direction made horizontal, and the grasp point `grasp_depth` below the highest
    point of the cloud under the open fingers' sweep (the closing span x the finger width), but
    no lower than keeps the fingertips `table_clearance` above the table (z = 0)."""

    grasp_depth: float = 0.005  # m below the top under the fingers (fingertips 3 cm down): tuned on train meshes
    finger_length: float = 0.05  # m
    finger_width: float = 0.02  # m
    finger_thickness: float = 0.012  # m
    palm: tuple = (0.20, 0.06)  # m: the palm's extent along and across the closing direction
    palm_above_tcp: float = 0.0334  # m from the grasp point up to the palm's underside
    table_clearance: float = 0.005  # m between the fingertips and the table
    max_opening: float = 0.08  # m
    workspace: float = 0.30  # m: planners ignore what lies outside the workspace square
    collision_check: bool = True  # rank last the grasps whose open fingers or palm would land on the cloud

    def grasp(self, point, closing, width: float, score: float, cloud: np.ndarray | None = None) -> Grasp | None:
        c = np.asarray(closing, float).copy()
        c[2] = 0.0
        if np.linalg.norm(c) < 1e-9:
            return None
        x = c / np.linalg.norm(c)
        z = np.array([0.0, 0.0, -1.0])
        T = np.eye(4)
        T[:3, 0], T[:3, 1], T[:3, 2] = x, np.cross(z, x), z
        p = np.asarray(point, float).copy()
        top = p[2] if cloud is None else self.top_under_fingers(cloud, p, x, p[2])
        p[2] = max(top - self.grasp_depth, self.finger_length / 2 + self.table_clearance)
        T[:3, 3] = p
        return Grasp(T, float(min(width, self.max_opening)), float(score))

    def top_under_fingers(self, cloud: np.ndarray, centre, x, default: float) -> float:
        """The 98th-percentile height of the cloud points (N x 3, world) the open fingers sweep."""
        d = cloud[:, :2] - np.asarray(centre, float)[:2]
        along = d @ x[:2]
        across = d @ np.array([-x[1], x[0]])
        inside = (np.abs(along) <= self.max_opening / 2 + self.finger_width / 2) & (np.abs(across) <= self.finger_width / 2)
        return float(np.percentile(cloud[inside, 2], 98)) if inside.sum() >= 5 else default

    def clear(self, grasp: Grasp, cloud: np.ndarray, margin: float = 0.005, min_points: int = 3) -> bool:
        """Whether the open hand reaches the grasp without landing on the cloud (N x 3, world):
        no point (beyond `min_points` of noise) inside either finger's footprint above the
        fingertips, nor inside the palm's footprint above its underside, `margin` around each."""
        if not self.collision_check:
            return True
        T = grasp.T_world_grasp
        x = T[:3, 0]
        d = cloud[:, :2] - T[:2, 3]
        along, across = d @ x[:2], d @ np.array([-x[1], x[0]])
        z = cloud[:, 2]
        tip = T[2, 3] - self.finger_length / 2
        offset = self.max_opening / 2 + self.finger_thickness / 2
        for side in (-1, 1):
            inside = (np.abs(along - side * offset) <= self.finger_thickness / 2 + margin) & \
                     (np.abs(across) <= self.finger_width / 2 + margin) & (z > tip + margin / 2)
            if inside.sum() >= min_points:
                return False
        palm = (np.abs(along) <= self.palm[0] / 2 + margin) & (np.abs(across) <= self.palm[1] / 2 + margin) & \
               (z > T[2, 3] + self.palm_above_tcp)
        return bool(palm.sum() < min_points)

    def keep_clear(self, grasps: list[Grasp], cloud: np.ndarray) -> list[Grasp]:
        """The grasps whose hand clears the cloud first (in their order), then the others: a
        planner proposes nothing only when it finds nothing at all."""
        clear = [self.clear(g, cloud) for g in grasps]
        return [g for g, c in zip(grasps, clear) if c] + [g for g, c in zip(grasps, clear) if not c]

    def from_robot_grasp(self, robot_grasp: dict, score: float, cloud: np.ndarray) -> Grasp | None:
        """The top-down grasp at a predictor's `robot_grasp` (its pose in the world), or None
        outside the workspace."""
        T = np.asarray(robot_grasp["T_base_grasp"])
        if not self.in_workspace(T[:3, 3]):
            return None
        return self.grasp(T[:3, 3], T[:3, 0], robot_grasp["width_m"], score, cloud)

    def in_workspace(self, p) -> bool:
        return bool(abs(p[0]) <= self.workspace / 2 and abs(p[1]) <= self.workspace / 2)
