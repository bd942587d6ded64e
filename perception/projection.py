"""Alignment and the projected depth image (cognitive-grasp paper, Sec. 5, Fig. 5).

Alignment: only the rotation about the table normal is estimated (as the paper): the object's
points are expressed in a table frame (z = table normal, origin under the centroid) and the
first principal axis of their horizontal coordinates is x (the object's frontal face is seen
along y). Sign ambiguities of PCA are fixed by the third moment (skewness positive along x)
and by viewing from the side where the surface is nearer.

Projection: onto the vertical plane spanned by x and z, as a grayscale depth image 0..255
(255 = nearest surface, 0 = empty), z-buffered. Normalisation: position (bounding box
centred) and size (the larger extent fills the image), or `keep_scale` with a fixed
`metres_per_image`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from perception.errors import GraspkitError


@dataclass
class ProjectionConfig:
    size: int = 32
    keep_scale: bool = False
    metres_per_image: float = 0.3
    margin: float = 0.05


def table_frame(points: np.ndarray, plane: np.ndarray) -> np.ndarray:
    """Points in the aligned table frame: z up (height above the table), x = principal axis."""
    n = plane[:3] / np.linalg.norm(plane[:3])
    h = points @ n + plane[3]
    foot = points - h[:, None] * n
    c = foot.mean(axis=0)
    # any horizontal basis, then PCA in it
    a = np.cross(n, [1.0, 0, 0]) if abs(n[0]) < 0.9 else np.cross(n, [0, 1.0, 0])
    a /= np.linalg.norm(a)
    b = np.cross(n, a)
    xy = np.column_stack([(foot - c) @ a, (foot - c) @ b])
    if len(xy) < 3:
        raise GraspkitError("too few points to align")
    _, vecs = np.linalg.eigh(np.cov(xy.T))  # the 2 x 2 covariance's eigenvectors: PCA of (x, y)
    major = vecs[:, -1]
    x2 = xy @ major
    if np.mean(x2 ** 3) < 0:
        major = -major
    ex = major[0] * a + major[1] * b
    ey = np.cross(n, ex)
    out = np.column_stack([(foot - c) @ ex, (foot - c) @ ey, h])
    if np.mean(out[:, 1] ** 3) > 0:  # view from the side where the surface is nearer
        out[:, 0], out[:, 1] = -out[:, 0], -out[:, 1]
    return out


def centred(points_table: np.ndarray) -> np.ndarray:
    return points_table - np.array([0.0, 0.0, points_table[:, 2].min()])


def project(points_table: np.ndarray, cfg: ProjectionConfig) -> np.ndarray:
    """(size, size) float32 in [0, 1] (x 255 gives the paper's 0..255 depth image)."""
    if len(points_table) == 0:
        raise GraspkitError("cannot project an empty point cloud")
    u, v, depth = points_table[:, 0], points_table[:, 2], points_table[:, 1]
    if cfg.keep_scale:
        span = cfg.metres_per_image
    else:
        span = max(np.ptp(u), np.ptp(v), 1e-6) * (1 + 2 * cfg.margin)
    cu, cv = (u.max() + u.min()) / 2, (v.max() + v.min()) / 2
    s = cfg.size
    col = np.clip(((u - cu) / span + 0.5) * s, 0, s - 1).astype(int)
    row = np.clip((0.5 - (v - cv) / span) * s, 0, s - 1).astype(int)
    d = depth - depth.min()
    near = 1.0 - d / max(d.max(), 1e-6)  # 1 = nearest surface
    img = np.zeros((s, s), np.float32)
    np.maximum.at(img, (row, col), (0.1 + 0.9 * near).astype(np.float32))
    return img
