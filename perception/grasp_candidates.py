"""6-DoF grasp candidates from one or more depth views, vectorised, and what each one's hand
sweeps: the sampler behind the learned grasp scorer (models/grasp_scorer.py) and its inputs.

1. **The view volume** (`ViewVolume`): the views' points above the table with normals (open3d,
   oriented towards the first camera) and a TSDF of the 0.30 m workspace cube whose every voxel
   is one of three states: UNKNOWN (no view saw it: behind every surface deeper than the
   truncation, or outside every frustum), FREE (observed in front of a surface) or OCCUPIED
   (observed just behind one, TSDF < 0). The antipodal sampler's collision check counts only
   OCCUPIED; the far side of every object seen from one view is UNKNOWN.
2. **Candidates** (`sample`): surface points with normals (n_z > `min_normal_z`), an approach
   drawn uniformly in a cone of `cone_deg` around -n, a yaw about it in [0, pi), the grasp point
   U(depths) behind the surface point; all in numpy at once. Each keeps the antipodal sampler's
   geometry (sim/antipodal.py, the Panda's fingers and palm): the points in the closing region
   (finger width by finger length by the opening) re-centred between the outermost two, at least
   `min_points` of them, an extent that fits the opening with `margin`, nothing where the palm
   would press, the fingertips over the table. Its geometric score is the antipodal sampler's.
3. **The sweep** (`sweep_states`): per candidate, how many of the hand's points (fingers and
   palm, swept from the pre-grasp pose 5 cm back) land in OCCUPIED and in UNKNOWN voxels, and
   whether a box of the hand reaches under the table top.
4. **The scorer's input** (`crops`): per candidate, in its gripper frame (x closing, z approach,
   origin the pad middle), the observed surface points inside the swept hand's box and the swept
   hand points that enter UNKNOWN voxels, a fixed number of each (drawn with a seeded generator,
   so a candidate rebuilt from a record is bit-identical), and a few global features.

Frames are graspkit's (sim/protocol.py `Grasp`): world z up, the table top at z = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from perception.errors import GraspkitError
from perception.tsdf import ORIGIN, WORKSPACE, integrate, table_scale

# the Panda hand in graspkit's grasp frame (origin the pad middle, x closing, z approach), metres
FINGER_WIDTH = 0.021  # along y
FINGER_THICKNESS = 0.0264  # along x, outside the opening
FINGER_Z = (-0.025, 0.029)  # finger base to fingertip
PALM = ((-0.104, 0.104), (-0.0316, 0.0316), (-0.109, -0.0174))  # x, y, z extents
PREGRASP = 0.05
MAX_OPENING = 0.08

UNKNOWN, FREE, OCCUPIED = 0, 1, 2  # voxel states
# the crop box in the gripper frame: the open fingers and the closing region, swept back to the pre-grasp pose
CROP = ((-(MAX_OPENING / 2 + FINGER_THICKNESS), MAX_OPENING / 2 + FINGER_THICKNESS), (PALM[1][0], PALM[1][1]),
        (FINGER_Z[0] - PREGRASP, FINGER_Z[1] + 0.01))
POINT_CHANNELS = ("x", "y", "z", "surface", "unknown", "nx", "ny", "nz")  # per crop point (xyz in units of 5 cm)
GLOBAL_CHANNELS = ("approach_x", "approach_y", "approach_z", "closing_z", "height", "width", "unknown_share",
                   "occupied_share", "table_clearance", "points_between")
POINT_SCALE = 0.05  # m: crop coordinates are divided by this


@dataclass
class CandidateConfig:
    workspace: float = WORKSPACE  # m: the square workspace centred on the origin, the table top z = 0
    voxel: float = 0.004  # m: the cloud's downsampling
    tsdf_resolution: int = 80  # TSDF voxels per side of the workspace cube
    table_scale: bool = True  # rescale the depth so that the table reads z = 0 (undoes a global depth scale)
    candidates: int = 2000  # candidates drawn per plan
    cone_deg: float = 25.0  # approaches drawn uniformly within this angle of the surface's inward normal
    depths: tuple = (0.0, 0.03)  # m: the grasp point U(lo, hi) behind the surface point along the approach
    min_normal_z: float = -0.1  # surface points whose normal points further down are not sampled
    per_point: int = 8  # candidates per sampled surface point (its approaches, yaws and depths)
    neighbours: int = 200  # cloud points looked at around each sampled surface point
    tip_clearance: float = 0.005  # m: downward approaches stop with the fingertips this far over the table
    max_opening: float = MAX_OPENING
    margin: float = 0.006  # m kept between the extent held and each finger
    band: float = FINGER_WIDTH  # m: the closing region's width across the closing axis
    min_points: int = 6  # points in the closing region at least
    palm_margin: float = 0.003  # m kept between the palm and the points between the fingers
    friction_deg: float = 30.0  # a normal within this of the closing axis counts as antipodal
    top_weight: float = 0.3  # geometric score per unit of approach pointing down
    fill_weight: float = 0.3  # geometric score for fingers that reach over the points between them
    hand_step: float = 0.0075  # m: spacing of the finger points the sweep is checked with ...
    palm_step: float = 0.015  # ... and of the palm's (the observed-occupied shell is 4 voxels, 1.5 cm, thick)
    surface_points: int = 128  # observed surface points per scorer input
    unknown_points: int = 64  # swept hand points in unknown space per scorer input

    @classmethod
    def from_dict(cls, d: dict | None) -> "CandidateConfig":
        d = dict(d or {})
        unknown = sorted(set(d) - set(cls.__dataclass_fields__))
        if unknown:
            raise GraspkitError(f"unknown candidate setting(s) {unknown} (known: {', '.join(cls.__dataclass_fields__)})")
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})


def hand_points(opening: float = MAX_OPENING, step: float = 0.0075, sweep: float = PREGRASP,
                palm_step: float | None = None) -> np.ndarray:
    """Points filling the open hand's fingers and palm (grasp frame), swept `sweep` back along
    the approach (the path from the pre-grasp pose); the palm at `palm_step` (default `step`)."""
    def box(lo, hi, s):
        axes = [np.arange(a, b + 1e-9, s) if b - a > s else np.array([(a + b) / 2]) for a, b in zip(lo, hi)]
        return np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)

    half = opening / 2
    parts = []
    for side in (-1, 1):
        xs = sorted((side * half, side * (half + FINGER_THICKNESS)))
        parts.append(box((xs[0], -FINGER_WIDTH / 2, FINGER_Z[0] - sweep), (xs[1], FINGER_WIDTH / 2, FINGER_Z[1]), step))
    parts.append(box((PALM[0][0], PALM[1][0], PALM[2][0] - sweep), (PALM[0][1], PALM[1][1], PALM[2][1]), palm_step or step))
    return np.concatenate(parts)


def hand_corners(opening: float = MAX_OPENING, sweep: float = PREGRASP) -> np.ndarray:
    half = opening / 2
    boxes = [((half, half + FINGER_THICKNESS), (-FINGER_WIDTH / 2, FINGER_WIDTH / 2), (FINGER_Z[0] - sweep, FINGER_Z[1])),
             ((-half - FINGER_THICKNESS, -half), (-FINGER_WIDTH / 2, FINGER_WIDTH / 2), (FINGER_Z[0] - sweep, FINGER_Z[1])),
             (PALM[0], PALM[1], (PALM[2][0] - sweep, PALM[2][1]))]
    return np.array([[x, y, z] for bx, by, bz in boxes for x in bx for y in by for z in bz])


HAND_CORNERS = hand_corners()


def check_view(depth, K, T) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    depth = np.asarray(depth, np.float32)
    if depth.ndim != 2:
        raise GraspkitError(f"a depth image is H x W, not shape {depth.shape}")
    K, T = np.asarray(K, float), np.asarray(T, float)
    if K.shape != (3, 3) or T.shape != (4, 4):
        raise GraspkitError(f"a camera needs K 3x3 and T_world_camera 4x4, not {K.shape} and {T.shape}")
    if not (np.isfinite(K).all() and np.isfinite(T).all()):
        raise GraspkitError("the camera's K or T_world_camera holds NaN or infinity")
    if not np.isfinite(depth).any():
        raise GraspkitError("the depth image has no valid reading (all NaN)")
    return depth, K, T


def checked_views(views, cfg: CandidateConfig) -> list:
    """The depth views (depth, K, T_world_camera) checked, each rescaled to the table where cfg.table_scale."""
    views = [check_view(*v) for v in views]
    if not views:
        raise GraspkitError("a view volume needs at least one depth view")
    if cfg.table_scale:
        views = [(d * table_scale(d, K, T, stride=4), K, T) for d, K, T in views]
    return views


def observed_cloud(views, cfg: CandidateConfig) -> tuple[np.ndarray, np.ndarray]:
    """(points, normals) of checked depth views in the workspace above the table, voxel-downsampled,
    normals towards the first camera: the cloud every candidate planner and the tool part model see."""
    import open3d as o3d

    from perception.geometry import backproject

    half = cfg.workspace / 2
    clouds = []
    for depth, K, T in views:
        pts = backproject(depth, K).reshape(-1, 3) @ T[:3, :3].T + T[:3, 3]
        pts = pts[np.isfinite(pts[:, 2])]
        keep = (np.abs(pts[:, 0]) <= half) & (np.abs(pts[:, 1]) <= half) & (pts[:, 2] > 0.004) & (pts[:, 2] < cfg.workspace)
        clouds.append(pts[keep])
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.concatenate(clouds)))
    pcd = pcd.voxel_down_sample(cfg.voxel)
    if len(pcd.points) >= 3:
        pcd.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2.5 * cfg.voxel, max_nn=30))
        pcd.orient_normals_towards_camera_location(views[0][2][:3, 3])
    points = np.asarray(pcd.points)
    return points, (np.asarray(pcd.normals) if pcd.has_normals() else np.zeros_like(points))


class ViewVolume:
    """The cloud (points, normals) and the voxel states of one or more depth views (module docstring)."""

    def __init__(self, views, cfg: CandidateConfig | None = None):
        self.cfg = cfg = cfg or CandidateConfig()
        views = checked_views(views, cfg)
        self.points, self.normals = observed_cloud(views, cfg)
        half = cfg.workspace / 2
        res = int(cfg.tsdf_resolution)
        self.voxel_size = cfg.workspace / res
        self.origin = np.array([-half, -half, ORIGIN[2]])
        tsdf, weight = integrate(views, res, cfg.workspace, self.origin)
        self.state = np.where(weight > 0, np.where(tsdf < 0, OCCUPIED, FREE), UNKNOWN).astype(np.uint8)
        self._tree = None

    @property
    def tree(self):
        from scipy.spatial import cKDTree

        if self._tree is None:
            self._tree = cKDTree(self.points)
        return self._tree

    def states_at(self, p: np.ndarray) -> np.ndarray:
        """Voxel states at world points (..., 3); outside the cube: FREE (nothing is there to hit)."""
        return self.states_at_voxels((p - self.origin.astype(p.dtype)) * np.asarray(1.0 / self.voxel_size, p.dtype))

    def states_at_voxels(self, v: np.ndarray) -> np.ndarray:
        """Voxel states at points in voxel units from the cube's corner (..., 3)."""
        n = self.state.shape[0]
        x, y, z = v[..., 0], v[..., 1], v[..., 2]
        inside = (x >= 0) & (x < n) & (y >= 0) & (y < n) & (z >= 0) & (z < n)
        flat = (np.clip(x, 0, n - 1).astype(np.int32) * n + np.clip(y, 0, n - 1).astype(np.int32)) * n + \
            np.clip(z, 0, n - 1).astype(np.int32)
        return np.where(inside, self.state.ravel()[flat], np.uint8(FREE))


def _frames(z: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """(C, 3, 3) frames [x closing, y, z approach] with approach z and the closing axis at `yaw` about it."""
    a = np.where(np.abs(z[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    x0 = np.cross(z, a)
    x0 /= np.linalg.norm(x0, axis=1, keepdims=True)
    y0 = np.cross(z, x0)
    x = np.cos(yaw)[:, None] * x0 + np.sin(yaw)[:, None] * y0
    return np.stack([x, np.cross(z, x), z], axis=2)


def cone(n: np.ndarray, cone_deg: float, rng) -> np.ndarray:
    """(C, 3) unit approaches drawn uniformly (by solid angle) within `cone_deg` of -n."""
    z = -n / np.linalg.norm(n, axis=1, keepdims=True)
    c = len(z)
    cos_t = 1.0 - rng.uniform(0.0, 1.0, c) * (1.0 - np.cos(np.radians(cone_deg)))
    phi = rng.uniform(0.0, 2 * np.pi, c)
    a = np.where(np.abs(z[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    u = np.cross(z, a)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(z, u)
    sin_t = np.sqrt(np.clip(1.0 - cos_t ** 2, 0.0, None))
    return cos_t[:, None] * z + sin_t[:, None] * (np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v)


@dataclass
class Candidates:
    """C grasp candidates: poses (C, 4, 4) with the pad middle at the origin, openings (C,), the
    antipodal sampler's geometric score (C,), the points between the fingers (C,)."""

    T: np.ndarray
    width: np.ndarray
    score: np.ndarray
    points_between: np.ndarray

    def __len__(self) -> int:
        return len(self.T)

    def take(self, idx) -> "Candidates":
        return Candidates(self.T[idx], self.width[idx], self.score[idx], self.points_between[idx])


def _empty() -> Candidates:
    return Candidates(np.zeros((0, 4, 4)), np.zeros(0), np.zeros(0), np.zeros(0, int))


def sample(vol: ViewVolume, rng, n: int | None = None) -> Candidates:
    """About `n` (default cfg.candidates) candidates drawn, those that hold points kept (module
    docstring): `n / per_point` surface points, `per_point` approaches, yaws and depths at each,
    sharing the point's neighbours (one k-d tree query per point, not per candidate)."""
    cfg = vol.cfg
    n = int(cfg.candidates if n is None else n)
    pts, nrm = vol.points, vol.normals
    ok = np.flatnonzero(nrm[:, 2] > cfg.min_normal_z) if len(pts) >= cfg.min_points else np.zeros(0, int)
    if not len(ok) or n <= 0:
        return _empty()
    m, per = max(1, n // cfg.per_point), int(cfg.per_point)
    i = ok[rng.choice(len(ok), size=m, replace=m > len(ok))]
    p = pts[i]
    z = cone(np.repeat(nrm[i], per, 0), cfg.cone_deg, rng)  # (m * per, 3)
    R = _frames(z, rng.uniform(0.0, np.pi, m * per))
    d = rng.uniform(*cfg.depths, m * per)
    pc = np.repeat(p, per, 0)
    down = z[:, 2] < -1e-3  # approaching downwards: no deeper than keeps the fingertips over the table
    deepest = np.where(down, (cfg.tip_clearance - pc[:, 2]) / np.where(down, z[:, 2], -1.0) - FINGER_Z[1], np.inf)
    d = np.minimum(d, deepest)
    reach = float(np.hypot(cfg.max_opening / 2 + FINGER_THICKNESS, FINGER_Z[1] + max(cfg.depths))) + 0.01
    k = min(int(cfg.neighbours), len(pts))
    dist, nb = vol.tree.query(p, k=k, distance_upper_bound=reach)
    nb, valid = nb.reshape(m, k), np.isfinite(dist.reshape(m, k))
    nb = np.where(valid, nb, 0)
    q = (pts[nb] - p[:, None])[:, None]  # (m, 1, k, 3)
    Rm = R.reshape(m, per, 3, 3)
    local = (q @ Rm).reshape(m * per, k, 3)  # columns of R: x closing, y, z approach
    xn = (nrm[nb][:, None] @ Rm[..., :1]).reshape(m * per, k)
    valid = np.repeat(valid, per, 0)
    lz = local[..., 2] - d[:, None]
    half_open = cfg.max_opening / 2
    region = valid & (np.abs(local[..., 1]) <= cfg.band / 2) & (lz >= FINGER_Z[0]) & (lz <= FINGER_Z[1]) & \
        (np.abs(local[..., 0]) <= half_open + FINGER_THICKNESS)
    count = region.sum(1)
    pressed = (region & (lz < PALM[2][1] + cfg.palm_margin)).any(1)
    xs = local[..., 0]
    lo = np.where(region, xs, np.inf).min(1)
    hi = np.where(region, xs, -np.inf).max(1)
    width = hi - lo
    keep = (count >= cfg.min_points) & ~pressed & (width + 2 * cfg.margin <= cfg.max_opening) & np.isfinite(d)
    if not keep.any():
        return _empty()
    keep = np.flatnonzero(keep)
    region, xs, xn, lz, lo, hi, width = region[keep], xs[keep], xn[keep], lz[keep], lo[keep], hi[keep], width[keep]
    cos_f = np.cos(np.radians(cfg.friction_deg))
    side_hi = region & (xs > (hi - 0.006)[:, None])
    side_lo = region & (xs < (lo + 0.006)[:, None])
    a_hi = (side_hi & (xn > cos_f)).sum(1) / np.maximum(side_hi.sum(1), 1)
    a_lo = (side_lo & (xn < -cos_f)).sum(1) / np.maximum(side_lo.sum(1), 1)
    fill = np.minimum(1.0, (FINGER_Z[1] - np.where(region, lz, np.inf).min(1)) / (FINGER_Z[1] - FINGER_Z[0]))
    zk, Rk = z[keep], R[keep]
    score = 0.5 * (a_hi + a_lo) + cfg.top_weight * np.maximum(0.0, -zk[:, 2]) + cfg.fill_weight * fill
    T = np.tile(np.eye(4), (len(keep), 1, 1))
    T[:, :3, :3] = Rk
    offset = np.stack([(lo + hi) / 2, np.zeros(len(keep)), d[keep]], 1)
    T[:, :3, 3] = pc[keep] + (Rk @ offset[:, :, None])[..., 0]
    return Candidates(T, np.minimum(width + 2 * cfg.margin, cfg.max_opening), score, count[keep])


_HAND_CACHE: dict = {}


def _hand(cfg: CandidateConfig) -> np.ndarray:
    key = (cfg.max_opening, cfg.hand_step, cfg.palm_step)
    if key not in _HAND_CACHE:
        _HAND_CACHE[key] = hand_points(cfg.max_opening, cfg.hand_step, palm_step=cfg.palm_step)
    return _HAND_CACHE[key]


@dataclass
class Sweep:
    """Per candidate: the hand points (of `hand_points`) in OCCUPIED and in UNKNOWN voxels, and
    the lowest corner of the hand's boxes over the table (m)."""

    occupied: np.ndarray
    unknown: np.ndarray
    lowest: np.ndarray
    hand_count: int

    @property
    def collides(self) -> np.ndarray:
        """The antipodal sampler's check: an observed-occupied voxel on the sweep, or a box under the table."""
        return (self.occupied > 0) | (self.lowest < 0.002)


def sweep_states(vol: ViewVolume, T: np.ndarray, chunk: int = 256) -> Sweep:
    """What the hand sweeps for poses T (C, 4, 4) (module docstring)."""
    T = np.asarray(T, float).reshape(-1, 4, 4)
    hand = _hand(vol.cfg)
    occ = np.zeros(len(T), int)
    unk = np.zeros(len(T), int)
    inv = 1.0 / vol.voxel_size
    hand_v = (hand * inv).astype(np.float32)  # in voxel units
    for s in range(0, len(T), chunk):
        Tc = T[s:s + chunk]
        t_v = ((Tc[:, :3, 3] - vol.origin) * inv).astype(np.float32)
        st = vol.states_at_voxels(hand_v @ Tc[:, :3, :3].transpose(0, 2, 1).astype(np.float32) + t_v[:, None])
        occ[s:s + chunk] = (st == OCCUPIED).sum(1)
        unk[s:s + chunk] = (st == UNKNOWN).sum(1)
    corners = np.einsum("hj,cij->chi", HAND_CORNERS, T[:, :3, :3]) + T[:, None, :3, 3]
    return Sweep(occ, unk, corners[..., 2].min(1) if len(T) else np.zeros(0), len(hand))


def to_gripper(T: np.ndarray, p: np.ndarray) -> np.ndarray:
    """World points p (..., 3) in the frame of pose T (4, 4)."""
    return (np.asarray(p, float) - T[:3, 3]) @ T[:3, :3]


def to_world(T: np.ndarray, q: np.ndarray) -> np.ndarray:
    return np.asarray(q, float) @ T[:3, :3].T + T[:3, 3]


def _keys(seeds: np.ndarray, ids: np.ndarray) -> np.ndarray:
    """Pseudo-random uint64 keys of (candidate seed pair, point id): a splitmix64 hash, so which points
    fill a candidate's slots depends on its seeds and the points alone, not on an order or a stream."""
    with np.errstate(over="ignore"):
        z = (seeds[:, :1].astype(np.uint64) * np.uint64(0x9E3779B97F4A7C15) + seeds[:, 1:2].astype(np.uint64)
             * np.uint64(0xBF58476D1CE4E5B9) + ids.astype(np.uint64) * np.uint64(0x94D049BB133111EB))
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        return z ^ (z >> np.uint64(31))


def _choose(ok: np.ndarray, keys: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Per row, the columns of the k smallest keys among those `ok` (sorted by key), and which slots hold one."""
    keys = np.where(ok, keys, np.iinfo(np.uint64).max)
    k_eff = min(k, keys.shape[1])
    part = np.argpartition(keys, k_eff - 1, axis=1)[:, :k_eff] if k_eff < keys.shape[1] else \
        np.tile(np.arange(keys.shape[1]), (len(keys), 1))
    order = np.argsort(np.take_along_axis(keys, part, 1), axis=1, kind="stable")
    cols = np.take_along_axis(part, order, 1)
    filled = np.take_along_axis(ok, cols, 1)
    if k_eff < k:
        pad = k - k_eff
        cols = np.concatenate([cols, np.zeros((len(cols), pad), cols.dtype)], 1)
        filled = np.concatenate([filled, np.zeros((len(cols), pad), bool)], 1)
    return cols, filled


@dataclass
class Crops:
    """The scorer's input for C candidates: points (C, P, 8) in POINT_CHANNELS, mask (C, P) 1 where a
    slot holds a point, globals (C, 10) in GLOBAL_CHANNELS; float32."""

    points: np.ndarray
    mask: np.ndarray
    globals: np.ndarray


def crops(vol: ViewVolume, cand: Candidates, seeds, sweep: Sweep | None = None, nearest: int = 512) -> Crops:
    """The scorer's inputs for candidates (module docstring). `seeds`: two integers per candidate
    (e.g. [scene seed, grasp index]) choosing which points fill its fixed slots (`_keys`): the
    `nearest` cloud points to the pad middle that lie in the crop box, and the swept hand points in
    unknown voxels."""
    cfg = vol.cfg
    C, S, U = len(cand), int(cfg.surface_points), int(cfg.unknown_points)
    seeds = np.asarray(seeds, np.int64).reshape(C, 2)
    sweep = sweep or sweep_states(vol, cand.T)
    pts_out = np.zeros((C, S + U, len(POINT_CHANNELS)), np.float32)
    mask = np.zeros((C, S + U), np.float32)
    glob = np.zeros((C, len(GLOBAL_CHANNELS)), np.float32)
    if not C:
        return Crops(pts_out, mask, glob)
    hand = _hand(cfg)
    lo, hi = np.array([b[0] for b in CROP]), np.array([b[1] for b in CROP])
    radius = float(np.linalg.norm(np.maximum(np.abs(lo), np.abs(hi))))
    R, t = cand.T[:, :3, :3], cand.T[:, :3, 3]
    if len(vol.points):
        k = min(int(nearest), len(vol.points))
        dist, nb = vol.tree.query(t, k=k, distance_upper_bound=radius)
        nb, found = nb.reshape(C, k), np.isfinite(dist.reshape(C, k))
        nb = np.where(found, nb, 0)
        q = (vol.points[nb] - t[:, None]) @ R  # (C, k, 3) in each gripper frame
        inside = found & np.all((q >= lo) & (q <= hi), axis=2)
        cols, filled = _choose(inside, _keys(seeds, nb), S)
        sel = np.take_along_axis(nb, cols, 1)
        pts_out[:, :S, :3] = np.take_along_axis(q, cols[..., None], 1) / POINT_SCALE
        pts_out[:, :S, 3] = 1.0
        pts_out[:, :S, 5:8] = vol.normals[sel] @ R
        mask[:, :S] = filled
    hp = hand @ R.transpose(0, 2, 1) + t[:, None]  # (C, H, 3) world
    unknown = vol.states_at(hp) == UNKNOWN
    cols, filled = _choose(unknown, _keys(seeds, np.arange(len(hand))[None] + 1_000_000_007), U)
    pts_out[:, S:, :3] = hand[cols] / POINT_SCALE
    pts_out[:, S:, 4] = 1.0
    mask[:, S:] = filled
    h = float(sweep.hand_count)
    glob[:, 0:3] = cand.T[:, :3, 2]
    glob[:, 3] = cand.T[:, 2, 0]
    glob[:, 4] = cand.T[:, 2, 3] / 0.1
    glob[:, 5] = cand.width / MAX_OPENING
    glob[:, 6] = sweep.unknown / h
    glob[:, 7] = sweep.occupied / h
    glob[:, 8] = np.clip(sweep.lowest / 0.05, -2.0, 2.0)
    glob[:, 9] = np.minimum(cand.points_between, 100) / 100.0
    return Crops(pts_out * mask[..., None], mask, glob)


def candidates_from_poses(vol: ViewVolume, T: np.ndarray, width: np.ndarray) -> Candidates:
    """Candidates at given poses (executed grasps of a record): the points between their fingers counted."""
    T = np.asarray(T, float).reshape(-1, 4, 4)
    cfg = vol.cfg
    count = np.zeros(len(T), int)
    if len(vol.points):
        near = vol.tree.query_ball_point(T[:, :3, 3], 0.08)
        for c, nb in enumerate(near):
            if nb:
                q = to_gripper(T[c], vol.points[np.asarray(nb)])
                count[c] = int(((np.abs(q[:, 1]) <= cfg.band / 2) & (q[:, 2] >= FINGER_Z[0]) & (q[:, 2] <= FINGER_Z[1]) &
                                (np.abs(q[:, 0]) <= cfg.max_opening / 2 + FINGER_THICKNESS)).sum())
    return Candidates(T, np.asarray(width, float).reshape(-1), np.zeros(len(T)), count)


def input_size(cfg: CandidateConfig) -> int:
    """The scorer's input length per candidate: every point's channels and its mask, then the globals."""
    return (int(cfg.surface_points) + int(cfg.unknown_points)) * (len(POINT_CHANNELS) + 1) + len(GLOBAL_CHANNELS)


def encode(c: Crops) -> np.ndarray:
    """(C, input_size) float32: the scorer's one input vector per candidate (points with their mask, then globals)."""
    pts = np.concatenate([c.points, c.mask[..., None]], axis=2)
    return np.concatenate([pts.reshape(len(pts), pts.shape[1] * pts.shape[2]), c.globals], axis=1).astype(np.float32)


def half_turn(x: np.ndarray, cfg: CandidateConfig) -> np.ndarray:
    """Encoded inputs of the same grasps turned half a turn about their approach (the fingers swapped:
    the same grasp): x, y and the normals' x, y negate, the closing axis's world z too."""
    P = int(cfg.surface_points) + int(cfg.unknown_points)
    ch = len(POINT_CHANNELS) + 1
    out = np.array(x, copy=True)
    pts = out[:, : P * ch].reshape(len(out), P, ch)
    for k in (0, 1, 5, 6):
        pts[..., k] *= -1.0
    out[:, P * ch + GLOBAL_CHANNELS.index("closing_z")] *= -1.0
    return out


def plan_inputs(vol: ViewVolume, cand: Candidates, seed: int = 0) -> tuple[np.ndarray, Sweep]:
    """Encoded scorer inputs of candidates at plan time (their slots seeded by [seed, index]) and their sweep."""
    sweep = sweep_states(vol, cand.T)
    return encode(crops(vol, cand, [[int(seed), k] for k in range(len(cand))], sweep)), sweep
