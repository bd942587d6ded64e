"""Sequential multi-view merging (cognitive-grasp paper, Fig. 2/6): for consecutive views,
SIFT matches on the intensity images are lifted to 3D with depth, a rigid transform is found
by RANSAC over 3-point samples with the SVD (Kabsch) solution, refined by point-to-plane ICP,
and each new view is merged into the accumulated cloud (in the first view's camera frame)."""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from perception.errors import GraspkitError
from perception.geometry import backproject, rotation_error_deg


def kabsch(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """4x4 rigid T minimising |T src - dst| over paired points (least squares, no reflection):
    open3d's point-to-point estimation (Umeyama/SVD)."""
    import open3d as o3d

    src, dst = np.asarray(src, np.float64), np.asarray(dst, np.float64)
    pairs = o3d.utility.Vector2iVector(np.repeat(np.arange(len(src), dtype=np.int32)[:, None], 2, axis=1))
    estimate = o3d.pipelines.registration.TransformationEstimationPointToPoint(with_scaling=False)
    return np.asarray(estimate.compute_transformation(
        o3d.geometry.PointCloud(o3d.utility.Vector3dVector(src)),
        o3d.geometry.PointCloud(o3d.utility.Vector3dVector(dst)), pairs))


def ransac_rigid(src: np.ndarray, dst: np.ndarray, threshold: float = 0.01, iterations: int = 1000,
                 seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Rigid transform from putative 3D correspondences: RANSAC over minimal 3-point samples
    (hypotheses scored all at once), then the least-squares fit on all inliers. Returns (T,
    inlier mask). The loop is written here rather than open3d's
    registration_ransac_based_on_correspondence so that a capture's registration depends only
    on `seed` (open3d draws its samples in parallel threads from a process-wide generator), which
    keeps runs with one seed identical and the capture cache valid."""
    n = len(src)
    if n < 3:
        raise GraspkitError(f"registration needs at least 3 correspondences, got {n}")
    rng = np.random.default_rng(seed)
    best, best_count = None, -1
    for _ in range(iterations):
        idx = rng.choice(n, 3, replace=False)
        T = kabsch(src[idx], dst[idx])
        err = np.linalg.norm(src @ T[:3, :3].T + T[:3, 3] - dst, axis=1)
        count = int((err < threshold).sum())
        if count > best_count:
            best, best_count = T, count
    inliers = np.linalg.norm(src @ best[:3, :3].T + best[:3, 3] - dst, axis=1) < threshold
    if inliers.sum() >= 3:
        best = kabsch(src[inliers], dst[inliers])
    return best, inliers


@dataclass
class RegistrationConfig:
    ratio: float = 0.75  # Lowe's ratio test
    ransac_threshold: float = 0.01  # metres
    ransac_iterations: int = 500
    min_inliers: int = 8
    icp: bool = True
    icp_distance: float = 0.006
    icp_voxel: float = 0.006
    icp_near: float = 0.2  # ICP uses points within this depth of the matched points' median (object + nearby table)
    icp_max_worsening: float = 1.2  # keep ICP only if the SIFT inliers' RMSE grows by less than this factor
    voxel: float = 0.004
    max_features: int = 2000
    seed: int = 0


@dataclass
class MergeResult:
    points: np.ndarray  # merged cloud, first camera frame
    T_first_view: list[np.ndarray]  # per view: view camera -> first camera
    inliers: list[int] = field(default_factory=list)


def view_points(depth: np.ndarray, K: np.ndarray) -> np.ndarray:
    p = backproject(depth, K).reshape(-1, 3)
    return p[np.isfinite(p[:, 2])]


def features(intensity: np.ndarray, cfg: RegistrationConfig):
    return cv2.SIFT_create(nfeatures=cfg.max_features).detectAndCompute(intensity, None)


def pairwise(intensity_a, depth_a, intensity_b, depth_b, K, cfg: RegistrationConfig,
             feats_a=None, feats_b=None) -> tuple[np.ndarray, int]:
    """T mapping view-b camera coordinates into view-a camera coordinates."""
    ka, da = feats_a if feats_a is not None else features(intensity_a, cfg)
    kb, db = feats_b if feats_b is not None else features(intensity_b, cfg)
    if da is None or db is None or len(ka) < 3 or len(kb) < 3:
        raise GraspkitError("registration failed: too few SIFT features in a view")
    matches = cv2.BFMatcher(cv2.NORM_L2).knnMatch(db, da, k=2)
    good = [m for m, n in (pair for pair in matches if len(pair) == 2) if m.distance < cfg.ratio * n.distance]
    pa, pb = backproject(depth_a, K), backproject(depth_b, K)
    src, dst = [], []
    for m in good:
        ub, vb = np.round(kb[m.queryIdx].pt).astype(int)
        ua, va = np.round(ka[m.trainIdx].pt).astype(int)
        qb, qa = pb[vb, ub], pa[va, ua]
        if np.isfinite(qb).all() and np.isfinite(qa).all():
            src.append(qb), dst.append(qa)
    if len(src) < cfg.min_inliers:
        raise GraspkitError(f"registration failed: {len(src)} SIFT matches with depth (need {cfg.min_inliers})")
    T, inl = ransac_rigid(np.array(src), np.array(dst), cfg.ransac_threshold, cfg.ransac_iterations, cfg.seed)
    if inl.sum() < cfg.min_inliers:
        raise GraspkitError(f"registration failed: {int(inl.sum())} RANSAC inliers (need {cfg.min_inliers})")
    if cfg.icp:
        src, dst = np.array(src)[inl], np.array(dst)[inl]
        near = np.median(dst[:, 2]) + cfg.icp_near
        a, b = view_points(depth_a, K), view_points(depth_b, K)
        refined = refine_icp(b[b[:, 2] < near], a[a[:, 2] < near], T, cfg)

        def rmse(M):
            return float(np.sqrt(np.mean(np.sum((src @ M[:3, :3].T + M[:3, 3] - dst) ** 2, axis=1))))

        # Point-to-plane ICP slides along a dominant table plane and spins on symmetric objects;
        # the SIFT inliers are the check that it refined rather than drifted.
        if rmse(refined) <= cfg.icp_max_worsening * rmse(T):
            T = refined
    return T, int(inl.sum())


def _cloud(points: np.ndarray, voxel: float, normals: bool = True):
    import open3d as o3d

    pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points.astype(np.float64)))
    pc = pc.voxel_down_sample(voxel)
    if normals:
        pc.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=4 * voxel, max_nn=30))
    return pc


def refine_icp(src: np.ndarray, dst: np.ndarray, init: np.ndarray, cfg: RegistrationConfig) -> np.ndarray:
    import open3d as o3d

    reg = o3d.pipelines.registration
    # point-to-plane needs normals on the target only
    result = reg.registration_icp(_cloud(src, cfg.icp_voxel, False), _cloud(dst, cfg.icp_voxel), cfg.icp_distance, init,
                                  reg.TransformationEstimationPointToPlane(),
                                  reg.ICPConvergenceCriteria(max_iteration=30))
    return np.asarray(result.transformation)


def merge_views(intensity, depth, K, cfg: RegistrationConfig) -> MergeResult:
    """Chain consecutive pairwise transforms; merge every view into the first camera frame."""
    Ts, inliers, clouds = [np.eye(4)], [], [view_points(depth[0], K)]
    feats = [features(im, cfg) for im in intensity]
    for k in range(1, len(depth)):
        T, n = pairwise(intensity[k - 1], depth[k - 1], intensity[k], depth[k], K, cfg, feats[k - 1], feats[k])
        Ts.append(Ts[-1] @ T)
        inliers.append(n)
        p = view_points(depth[k], K)
        clouds.append(p @ Ts[-1][:3, :3].T + Ts[-1][:3, 3])
    merged = _cloud(np.concatenate(clouds), cfg.voxel, normals=False)
    return MergeResult(np.asarray(merged.points), Ts, inliers)


def registration_errors(T_est: list[np.ndarray], T_world_camera: list[np.ndarray]) -> tuple[list[float], list[float]]:
    """Per consecutive pair: rotation error (deg) and translation error (mm) of the estimated
    relative transform against the renderer's ground truth."""
    rot, trans = [], []
    for k in range(1, len(T_est)):
        est = np.linalg.inv(T_est[k - 1]) @ T_est[k]
        gt = np.linalg.inv(T_world_camera[k - 1]) @ T_world_camera[k]
        rot.append(rotation_error_deg(est[:3, :3], gt[:3, :3]))
        trans.append(float(1000 * np.linalg.norm(est[:3, 3] - gt[:3, 3])))
    return rot, trans
