"""What a physics-benchmark planner receives and returns (docs/planner_api.md is the user's page).

Frames and units: metres and radians; the world frame has the table top at z = 0 and the square
workspace centred on the origin (x, y within +-workspace/2, 0.15 m for VGN's and Edge's 0.30 m).
A `Grasp` is 4x4 in the world frame: its origin the middle of the finger pads (2.5 cm in from the
fingertips), z the approach (towards the object), x the closing direction, y = z x x. VGN's and
Edge's own TCPs sit elsewhere along z; sim/vgn.py converts, so a planner never sees them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


@dataclass
class Grasp:
    """A 6-DoF grasp: a pose and an opening. The grasp point is the middle of the finger pads, 2.5 cm
    in from the fingertips (sim/vgn.py converts it to VGN's TCP for the Panda hand)."""

    T_world_grasp: np.ndarray  # 4x4: origin the grasp point, z approach, x closing
    width: float  # m, the opening the planner asks for (the hand opens fully before the approach)
    score: float

    def as_dict(self) -> dict:
        from perception.grasp_pose import rotation_to_quaternion

        T = np.asarray(self.T_world_grasp)
        return {"position_m": [round(float(v), 5) for v in T[:3, 3]],
                "quaternion_xyzw": [round(float(v), 5) for v in rotation_to_quaternion(T[:3, :3])],
                "width_m": round(float(self.width), 5), "score": round(float(self.score), 5)}


@dataclass
class SensorInput:
    """What a planner sees: one RGB-D view without its ground truth."""

    rgb: np.ndarray  # HxWx3 uint8
    depth: np.ndarray  # HxW float32, metres along the optical axis; NaN where the sensor gives no reading
    K: np.ndarray  # 3x3 pinhole intrinsics
    T_world_camera: np.ndarray  # 4x4, OpenCV camera frame (z forward, y down)


class Planner(Protocol):
    """Anything with a name, a view and `plan` benchmarks: `python simulate.py planner=my_pkg.mod:MyPlanner`."""

    name: str
    view: str  # the camera placement the planner works from (overhead | side | edge); simulate.py view= sets it

    def plan(self, sensor: SensorInput, rng: np.random.Generator) -> list[Grasp]:
        """Grasps in the world frame, best first (empty: nothing to grasp)."""


def world_cloud(sensor: SensorInput) -> np.ndarray:
    """HxWx3 world-frame points of the depth image (NaN where no reading)."""
    from perception.geometry import backproject

    pts = backproject(sensor.depth, sensor.K)
    T = sensor.T_world_camera
    return pts @ T[:3, :3].T + T[:3, 3]


def valid_points(sensor: SensorInput) -> np.ndarray:
    """The view's world-frame points with a reading, N x 3."""
    pts = world_cloud(sensor).reshape(-1, 3)
    return pts[np.isfinite(pts[:, 2])]
