"""From a capture to the object's point cloud (cognitive-grasp paper, Sec. 6.2 and Fig. 6c):
bi-layer (foreground / background) segmentation from depth continuity in each view, then
plane reduction: RANSAC finds the table (`table_plane`) and the table and everything
under it is removed; the largest remaining cluster is the object.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from perception.errors import GraspkitError


@dataclass
class SegmentationConfig:
    jump: float = 0.03  # relative depth jump (fraction of depth) that separates layers
    min_region: int = 2000  # pixels
    layer_gap: float = 0.3  # metres behind the nearest region that still count as foreground
    plane_distance: float = 0.005  # RANSAC inlier distance (m)
    plane_iterations: int = 500
    min_height: float = 0.006  # points this close to the table, or under it, are removed
    cluster_eps: float = 0.03  # DBSCAN radius (m): joins object parts split by sensor holes (a mug and its handle)
    cluster_min_points: int = 10
    cluster_voxel: float = 0.0  # m: > 0 clusters voxel centres instead of every point (faster on full captures)
    min_object_points: int = 50
    seed: int = 0


def foreground_mask(depth: np.ndarray, cfg: SegmentationConfig) -> np.ndarray:
    """Bi-layer segmentation: split the view into regions of continuous depth (no jump above
    `jump` x depth between neighbours); the foreground layer is every region of at least
    `min_region` pixels whose median depth is within `layer_gap` of the nearest such region
    (object and the table under it), the background the rest (walls, far clutter)."""
    valid = np.isfinite(depth)
    if not valid.any():
        raise GraspkitError("depth has no valid reading (all NaN)")
    d = np.where(valid, depth, 0).astype(np.float32)
    gx = np.abs(np.diff(d, axis=1, append=d[:, -1:]))
    gy = np.abs(np.diff(d, axis=0, append=d[-1:]))
    edge = (np.maximum(gx, gy) > cfg.jump * np.maximum(d, 1e-3)) | ~valid
    count, labels, stats, _ = cv2.connectedComponentsWithStats((~edge).astype(np.uint8), connectivity=4)
    regions = [i for i in range(1, count) if stats[i, cv2.CC_STAT_AREA] >= cfg.min_region]
    if not regions:
        raise GraspkitError("bi-layer segmentation found no foreground region")
    medians = {i: float(np.median(depth[labels == i])) for i in regions}
    nearest = min(medians.values())
    keep = [i for i in regions if medians[i] <= nearest + cfg.layer_gap]
    # the thin object parts between depth jumps are foreground too when they sit inside it
    mask = np.isin(labels, keep)
    grown = cv2.dilate(mask.astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
    return (mask | (grown & valid))


SCORE_POINTS = 4096  # RANSAC hypotheses are counted on this many of the points


def table_plane(points: np.ndarray, cfg: SegmentationConfig) -> np.ndarray:
    """(a, b, c, d) with unit normal pointing to the camera side (the origin of the first
    view's frame), so heights above the table are positive.

    RANSAC written here rather than open3d's `segment_plane`, whose parallel sampling gives
    another plane from run to run with the same seed (measured: 3 of 26 segmentations differed
    between two runs). `plane_iterations` planes through random point triples are counted on a
    seeded sample of SCORE_POINTS points; the best one's inliers among all points are refit by
    least squares (as open3d does)."""
    pts = np.asarray(points, np.float64).reshape(-1, 3)
    finite = np.isfinite(pts).all(axis=1)
    if not finite.all():  # (the copy only where needed: 3 ms of a capture's plane fit)
        pts = pts[finite]
    if len(pts) < 3:
        raise GraspkitError("point cloud is empty: nothing to segment")
    rng = np.random.default_rng(cfg.seed)
    score = pts if len(pts) <= SCORE_POINTS else pts[rng.choice(len(pts), SCORE_POINTS, replace=False)]
    tri = pts[rng.integers(0, len(pts), size=(max(1, int(cfg.plane_iterations)), 3))]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(normal, axis=1)
    ok = length > 1e-12
    if not ok.any():
        raise GraspkitError("the points lie on a line: no table plane")
    normal, origin = normal[ok] / length[ok, None], tri[ok, 0]
    offset = -(normal * origin).sum(axis=1)
    distance = normal.astype(np.float32) @ score.T.astype(np.float32)  # (hypotheses, points)
    distance += offset.astype(np.float32)[:, None]
    count = (np.abs(distance, out=distance) < cfg.plane_distance).sum(axis=1, dtype=np.int32)
    best = int(np.argmax(count))
    inliers = pts[np.abs(pts @ normal[best] + offset[best]) < cfg.plane_distance]
    plane = np.append(normal[best], offset[best])
    if len(inliers) >= 3:
        centre = inliers.mean(axis=0)
        q = inliers - centre
        n = np.linalg.eigh(q.T @ q)[1][:, 0]  # the direction of least spread
        plane = np.append(n, -n @ centre)
    return plane if plane[3] > 0 else -plane


def remove_table(points: np.ndarray, cfg: SegmentationConfig, plane: np.ndarray | None = None):
    """Object points (largest cluster above the table) and the table plane."""
    import open3d as o3d

    points = np.asarray(points, dtype=np.float64)
    finite = np.isfinite(points).all(axis=1)
    if not finite.all():
        points = points[finite]
    plane = table_plane(points, cfg) if plane is None else plane
    above = points[points @ plane[:3] + plane[3] > cfg.min_height]
    if len(above) < cfg.min_object_points:
        raise GraspkitError(f"no object above the table plane ({len(above)} points)")
    if cfg.cluster_voxel > 0:  # DBSCAN on voxel centres, each point takes its voxel's cluster
        keys, inverse, counts = np.unique(np.floor(above / cfg.cluster_voxel).astype(np.int64), axis=0,
                                          return_inverse=True, return_counts=True)
        centres = np.zeros((len(keys), 3))
        np.add.at(centres, inverse.ravel(), above)
        centres /= counts[:, None]
        pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(centres))
        labels = np.asarray(pc.cluster_dbscan(cfg.cluster_eps, cfg.cluster_min_points))[inverse.ravel()]
    else:
        pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(above))
        labels = np.asarray(pc.cluster_dbscan(cfg.cluster_eps, cfg.cluster_min_points))
    if labels.max() < 0:
        raise GraspkitError("no object cluster above the table")
    sizes = np.bincount(labels[labels >= 0])
    obj = above[labels == int(np.argmax(sizes))]
    if len(obj) < cfg.min_object_points:
        raise GraspkitError(f"object cluster too small ({len(obj)} points)")
    return obj, plane, int((sizes >= cfg.min_object_points).sum())
