"""A 6-DoF antipodal grasp sampler, nothing learned: the baseline every learned planner must beat.

From one depth image and its camera, as every planner works:

1. **Observation.** The depth's points in the workspace above the table, downsampled to
   `voxel` with normals (open3d, oriented towards the camera), and a TSDF of the workspace
   (open3d's `UniformTSDFVolume`, `tsdf_resolution`^3 over the 0.30 m cube, truncation 4 voxels).
2. **Candidates** as VGN and GPD sample them: a surface point p with normal n (n_z > -0.1),
   the approach along -n, `yaws` rotations about it, and the grasp point `depths` behind the
   surface along the approach.
3. **Score** from the points between the fingers (the closing region: the finger width by the
   finger length by the opening): the grasp is re-centred between the two outermost points along
   the closing axis; it needs `min_points` there and an extent the opening holds with `margin`
   each side, and no point where the palm would press; its score is the antipodality (the share of points at each side whose normal lies
   within `friction_deg` of the closing axis), plus `top_weight` x how far the approach points
   down, plus `fill_weight` x how far the fingers reach over the points.
4. **Collision check** of the best candidates against the TSDF with the hand's geometry (the
   Panda's fingers and palm, swept from the pre-grasp pose 5 cm back): any hand point at an
   observed voxel behind a surface (TSDF < 0), or a fingertip under the table, rejects it.

Grasps are graspkit's (sim/protocol.py `Grasp`: x the closing direction, the pad middle).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# the Panda hand in graspkit's grasp frame, its points and boxes, live in one place (the scorer's sampler)
from perception.grasp_candidates import FINGER_THICKNESS, FINGER_WIDTH, FINGER_Z, HAND_CORNERS, PALM, PREGRASP  # noqa: F401
from perception.grasp_candidates import hand_points
from perception.tsdf import table_scale
from sim.protocol import Grasp, SensorInput


@dataclass
class AntipodalConfig:
    workspace: float = 0.30  # m: the square workspace centred on the origin, the table top z = 0
    voxel: float = 0.004  # m: the cloud's downsampling
    tsdf_resolution: int = 80  # TSDF voxels per side of the 0.30 m workspace cube
    points: int = 192  # surface points sampled per plan
    yaws: int = 6  # rotations about the approach over pi (VGN's 6)
    depths: tuple = (0.005, 0.015, 0.025)  # m: the grasp point behind the surface point along the approach
    tip_clearance: float = 0.005  # m: the fingertips stop this far over the table
    max_opening: float = 0.08
    margin: float = 0.006  # m kept between the extent held and each finger
    band: float = FINGER_WIDTH  # m: the width (across the closing axis) of the band whose points the fingers must clear
    min_points: int = 6  # points between the fingers at least
    friction_deg: float = 30.0  # a normal within this of the closing axis counts as antipodal
    top_weight: float = 0.3  # score per unit of approach pointing down
    fill_weight: float = 0.3  # score for fingers that reach over the points between them
    both_sides: bool = False  # antipodality: the worse side's (True) or the mean of both sides'
    width_weight: float = 0.0  # score lost per unit of the opening the extent held takes
    table_scale: bool = True  # rescale the depth so that the table reads z = 0 (undoes a global depth scale)
    palm_margin: float = 0.003  # m kept between the palm and the points between the fingers
    checked: int = 3000  # candidates collision-checked at most, in score order
    keep: int = 3  # grasps returned, best first


def _rotations(z: np.ndarray, yaws: int) -> np.ndarray:
    """(yaws, 3, 3) frames with approach z and closing axes x spread over pi about it."""
    a = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x0 = np.cross(z, a)
    x0 /= np.linalg.norm(x0)
    y0 = np.cross(z, x0)
    out = np.empty((yaws, 3, 3))
    for k, t in enumerate(np.arange(yaws) * np.pi / yaws):
        x = np.cos(t) * x0 + np.sin(t) * y0
        out[k] = np.column_stack([x, np.cross(z, x), z])
    return out




class Observation3D:
    """The cloud (points, normals) and the TSDF of one depth image over the workspace."""

    def __init__(self, sensor: SensorInput, cfg: AntipodalConfig):
        import open3d as o3d

        from dataclasses import replace

        from sim.top_down import valid_points

        self.cfg = cfg
        T = np.asarray(sensor.T_world_camera, float)
        depth = np.asarray(sensor.depth, np.float32)
        if cfg.table_scale:
            depth = depth * table_scale(depth, sensor.K, T)
        pts = valid_points(replace(sensor, depth=depth))
        half = cfg.workspace / 2
        keep = (np.abs(pts[:, 0]) <= half) & (np.abs(pts[:, 1]) <= half) & (pts[:, 2] > 0.004) & (pts[:, 2] < cfg.workspace)
        pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts[keep]))
        pcd = pcd.voxel_down_sample(cfg.voxel)
        if len(pcd.points) >= 3:
            pcd.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2.5 * cfg.voxel, max_nn=30))
            pcd.orient_normals_towards_camera_location(T[:3, 3])
        self.points = np.asarray(pcd.points)
        self.normals = np.asarray(pcd.normals) if pcd.has_normals() else np.zeros_like(self.points)
        # the TSDF: the workspace cube from 5 cm under the table top (perception/tsdf.py)
        from perception.tsdf import ORIGIN, integrate

        res = int(cfg.tsdf_resolution)
        self.voxel_size = cfg.workspace / res
        self.origin = np.array([-half, -half, ORIGIN[2]])
        tsdf, weight = integrate([(depth, sensor.K, T)], res, cfg.workspace, self.origin)
        self.occupied = (weight > 0) & (tsdf < 0)  # observed, behind a surface

    def collides(self, T_world_grasp: np.ndarray, hand: np.ndarray) -> bool:
        corners = HAND_CORNERS @ T_world_grasp[:3, :3].T + T_world_grasp[:3, 3]
        if corners[:, 2].min() < 0.002:  # the hand's boxes reach under the table top (z = 0)
            return True
        p = hand @ T_world_grasp[:3, :3].T + T_world_grasp[:3, 3]
        idx = np.floor((p - self.origin) / self.voxel_size).astype(int)
        n = self.occupied.shape[0]
        inside = np.all((idx >= 0) & (idx < n), axis=1)
        idx = idx[inside]
        return bool(self.occupied[idx[:, 0], idx[:, 1], idx[:, 2]].any())


class AntipodalPlanner:
    """The antipodal sampler behind `sim.protocol.Planner` (module docstring)."""

    def __init__(self, cfg: AntipodalConfig | None = None, view: str = "side", name: str = "antipodal"):
        self.cfg = cfg or AntipodalConfig()
        self.view = view
        self.name = name
        self._hand = hand_points(self.cfg.max_opening)

    def set_decode(self, fields: dict) -> None:
        """Override AntipodalConfig fields (simulate.py +decode.FIELD=VALUE); the name says so."""
        from dataclasses import fields as dc_fields, replace

        from perception.errors import GraspkitError

        known = [f.name for f in dc_fields(self.cfg)]
        unknown = sorted(set(fields) - set(known))
        if unknown:
            raise GraspkitError(f"decode: unknown antipodal setting(s) {unknown} (known: {', '.join(known)})")
        self.cfg = replace(self.cfg, **{k: tuple(v) if isinstance(v, list) else v for k, v in fields.items()})
        self._hand = hand_points(self.cfg.max_opening)
        if fields:
            self.name += " (" + ", ".join(f"{k} {v}" for k, v in sorted(fields.items())) + ")"

    def candidates(self, obs: Observation3D, rng) -> list[tuple[float, np.ndarray, float]]:
        """(score, T_world_grasp, width) of every candidate that holds points, best first."""
        from scipy.spatial import cKDTree

        cfg = self.cfg
        pts, nrm = obs.points, obs.normals
        if len(pts) < cfg.min_points:
            return []
        ok = np.flatnonzero(nrm[:, 2] > -0.1)
        if not len(ok):
            return []
        chosen = rng.choice(ok, size=min(cfg.points, len(ok)), replace=False)
        tree = cKDTree(pts)
        reach = np.hypot(cfg.max_opening / 2, FINGER_Z[1] + max(cfg.depths)) + 0.01
        cos_f = np.cos(np.radians(cfg.friction_deg))
        half_open = cfg.max_opening / 2
        out = []
        for i in chosen:
            p, n = pts[i], nrm[i]
            z = -n / np.linalg.norm(n)
            near = np.asarray(tree.query_ball_point(p, reach + max(cfg.depths)))
            if len(near) < cfg.min_points:
                continue
            q, qn = pts[near] - p, nrm[near]
            for R in _rotations(z, cfg.yaws):
                local = q @ R  # columns of R: x closing, y, z approach
                ln = qn @ R
                depths = cfg.depths
                if R[2, 2] < -1e-3:  # approaching downwards: no deeper than keeps the fingertips over the table
                    deepest = (cfg.tip_clearance - p[2]) / R[2, 2] - FINGER_Z[1]
                    depths = sorted({min(d, deepest) for d in cfg.depths})
                for d in depths:
                    lz = local[:, 2] - d
                    # every point the closed span of the hand sweeps (between and under the fingers)
                    region = (np.abs(local[:, 1]) <= cfg.band / 2) & (lz >= FINGER_Z[0]) & (lz <= FINGER_Z[1]) & \
                             (np.abs(local[:, 0]) <= half_open + FINGER_THICKNESS)
                    if region.sum() < cfg.min_points:
                        continue
                    if (lz[region] < PALM[2][1] + cfg.palm_margin).any():  # the palm would press on them
                        continue
                    xs = local[region, 0]
                    lo, hi = xs.min(), xs.max()
                    width = hi - lo
                    if width + 2 * cfg.margin > cfg.max_opening:
                        continue
                    centre = (lo + hi) / 2
                    # antipodality: normals at each side within the friction cone of the closing axis
                    xn = ln[region, 0]
                    side_hi = xs > hi - 0.006
                    side_lo = xs < lo + 0.006
                    a_hi, a_lo = np.mean(xn[side_hi] > cos_f), np.mean(xn[side_lo] < -cos_f)
                    anti = min(a_hi, a_lo) if cfg.both_sides else 0.5 * (a_hi + a_lo)
                    fill = min(1.0, (FINGER_Z[1] - lz[region].min()) / (FINGER_Z[1] - FINGER_Z[0]))
                    score = anti + cfg.top_weight * max(0.0, -z[2]) + cfg.fill_weight * fill - \
                        cfg.width_weight * (width + 2 * cfg.margin) / cfg.max_opening
                    T = np.eye(4)
                    T[:3, :3] = R
                    T[:3, 3] = p + R @ np.array([centre, 0.0, d])
                    out.append((float(score), T, float(min(width + 2 * cfg.margin, cfg.max_opening))))
        out.sort(key=lambda t: -t[0])
        return out

    def plan(self, sensor: SensorInput, rng) -> list[Grasp]:
        obs = Observation3D(sensor, self.cfg)
        grasps = []
        for score, T, width in self.candidates(obs, rng)[: self.cfg.checked]:
            if not obs.collides(T, self._hand):
                grasps.append(Grasp(T, width, score))
                if len(grasps) >= self.cfg.keep:
                    break
        return grasps
