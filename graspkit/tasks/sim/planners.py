"""Grasp planners for the physics benchmark (sim/), behind `sim.protocol.Planner`: adapters over
exports (scene, grasp2d) and two trivial baselines.

Every planner here is top-down: it picks a point and a closing direction in the image, and the
grasp approaches straight down (world -z) with the closing direction made horizontal, its depth
set from the cloud under the fingers (`TopDown`). Every planner's grasps then pass one check on
the depth cloud, as a robot's executor would: grasps whose open fingers or palm would land on
something go last (`TopDown.clear`). The hand opens fully for the approach; the planner's
opening is recorded.

- scene export: the scene paper's pipeline (segmentation, region properties, a grasp across
  the major axis at the object's depth); objects whose grasp would land the open fingers on
  another object come last, then the highest objects first.
- grasp2d export (GG-CNN2, GR-ConvNet, grasp_unet): the net's best pixels, through the depth
  and K into 3D; the opening from the width map.
- highest: the highest point of the cloud in the workspace, a random closing direction.
- random: a random pixel on something above the table, a random closing direction.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspkit.errors import GraspkitError
from sim.protocol import Grasp, SensorInput

TRIVIAL = ("highest", "random")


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


def world_cloud(sensor: SensorInput) -> np.ndarray:
    """HxWx3 world-frame points of the depth image (NaN where no reading)."""
    from perception.geometry import backproject

    pts = backproject(sensor.depth, sensor.K)
    T = sensor.T_world_camera
    return pts @ T[:3, :3].T + T[:3, 3]


def valid_points(sensor: SensorInput) -> np.ndarray:
    pts = world_cloud(sensor).reshape(-1, 3)
    return pts[np.isfinite(pts[:, 2])]


class TrivialPlanner:
    """highest: the highest point in the workspace; random: a random point at least `min_height`
    above the table. Both with a random closing direction and the full opening. With more than
    one candidate (`random:8`), the collision check picks among them: a sampling planner with
    a geometric check and nothing learned, between the trivial baselines and the planners."""

    view = "overhead"

    def __init__(self, kind: str, top_down: TopDown | None = None, min_height: float = 0.01, candidates: int = 1):
        if kind not in TRIVIAL:
            raise GraspkitError(f"unknown trivial planner '{kind}' ({', '.join(TRIVIAL)})")
        if candidates < 1:
            raise GraspkitError(f"a {kind} planner needs at least 1 candidate, not {candidates}")
        self.name = kind if candidates == 1 else f"{kind} x{candidates} (collision-checked samples)"
        self.kind = kind
        self.top_down = top_down or TopDown()
        self.min_height = min_height
        self.candidates = candidates

    def plan(self, sensor: SensorInput, rng) -> list[Grasp]:
        """highest: the highest point at `candidates` random closing directions; random:
        `candidates` random (pixel, direction) pairs; the first whose hand clears the cloud
        (else the first)."""
        cloud = valid_points(sensor)
        half = self.top_down.workspace / 2
        ok = (np.abs(cloud[:, 0]) <= half) & (np.abs(cloud[:, 1]) <= half) & (cloud[:, 2] > self.min_height)
        if not ok.any():
            return []
        cand = cloud[ok]
        if self.kind == "highest":
            points = [cand[int(np.argmax(cand[:, 2]))]] * self.candidates
        else:
            points = [cand[int(i)] for i in rng.integers(len(cand), size=self.candidates)]
        grasps = []
        for p in points:
            a = rng.uniform(0, np.pi)
            g = self.top_down.grasp(p, [np.cos(a), np.sin(a), 0.0], self.top_down.max_opening, 1.0, cloud)
            if g is not None:
                grasps.append(g)
        return self.top_down.keep_clear(grasps, cloud)[:1]


def _camera(sensor: SensorInput):
    from perception.grasp_pose import CameraConfig

    return CameraConfig(np.asarray(sensor.K, float), np.asarray(sensor.T_world_camera, float))


class ScenePlanner:
    view = "overhead"

    def __init__(self, export_dir: Path, top_down: TopDown | None = None):
        from graspkit.tasks.scene.predictor import ScenePredictor

        self.predictor = ScenePredictor(export_dir)
        self.name = f"scene ({self.predictor.meta.get('model', 'export')})"
        self.top_down = top_down or TopDown()

    def plan(self, sensor: SensorInput, rng) -> list[Grasp]:
        objects = self.predictor.predict(sensor.rgb, sensor.depth, _camera(sensor))
        cloud = valid_points(sensor)
        ranked = []
        for o in objects:
            g = self.top_down.from_robot_grasp(o["robot_grasp"], o["score"], cloud)
            if g is not None:
                # first: grasps whose fingers land on no other object and whose object fits the
                # opening, then the highest objects first
                blocked = bool(o["grasp"]["collision"]) or o["robot_grasp"]["width_m"] > self.top_down.max_opening
                ranked.append((blocked, -g.T_world_grasp[2, 3], g))
        ranked.sort(key=lambda t: (t[0], t[1]))
        return self.top_down.keep_clear([g for _, _, g in ranked], cloud)


class Grasp2DPlanner:
    view = "overhead"

    def __init__(self, export_dir: Path, top_down: TopDown | None = None, top_k: int = 10):
        from graspkit.tasks.grasp2d.predictor import Grasp2DPredictor

        self.predictor = Grasp2DPredictor(export_dir)
        self.name = str(self.predictor.meta.get("model", "grasp2d"))
        self.top_down = top_down or TopDown()
        self.top_k = top_k

    def plan(self, sensor: SensorInput, rng) -> list[Grasp]:
        result = self.predictor.predict(sensor.rgb, sensor.depth.astype(np.float32), _camera(sensor), self.top_k)
        cloud = valid_points(sensor)
        grasps = (self.top_down.from_robot_grasp(g["robot_grasp"], g["quality"], cloud) for g in result["grasps"])
        return self.top_down.keep_clear([g for g in grasps if g is not None], cloud)


def load_planner(spec: str, top_down: TopDown | None = None):
    """A planner from its name: `highest`, `random` (`random:8`: 8 collision-checked samples), or
    an export folder of a task that plans grasps (scene, grasp2d). Anything else is a one-line error."""
    kind, sep, count = spec.partition(":")
    if kind in TRIVIAL:
        if sep and not count.isdigit():
            raise GraspkitError(f"planner '{spec}': the candidates after ':' must be a whole number")
        return TrivialPlanner(kind, top_down, candidates=int(count) if sep else 1)
    folder = Path(spec)
    from graspkit import export as ex

    if not folder.exists():
        raise GraspkitError(f"planner '{spec}' is neither {' nor '.join(TRIVIAL)} nor an export folder")
    meta = ex.read_meta(folder)
    task = meta.get("task")
    if task == "scene":
        return ScenePlanner(folder, top_down)
    if task == "grasp2d":
        return Grasp2DPlanner(folder, top_down)
    raise GraspkitError(f"{folder}: a '{task}' export gives no grasps (planners: scene or grasp2d exports, "
                        f"{', '.join(TRIVIAL)})")
