"""Planar (Cornell-style) grasps: rectangles, the per-pixel grasp maps of GG-CNN, and the
grasps read back from predicted maps.

A grasp is (x, y, angle, length, jaw) in image pixels. `length` is the gripper opening, along
the rectangle's first edge (corner 0 -> corner 1, the Cornell and GG-CNN reading); `angle` is
that edge's direction, counter-clockwise in the image (y points down), wrapped to
[-90, 90) degrees; `jaw` is the size of the gripper plates, along the other edge.

Training maps (GG-CNN, Morrison et al. 2018): inside the middle third (along the opening) of
each positive rectangle, quality 1, cos 2θ, sin 2θ and the opening over `width_norm`; 0
elsewhere. Decoding: the Gaussian-filtered quality map's local maxima, best first, with the
angle and opening read at each peak.
"""

from __future__ import annotations

import cv2
import numpy as np

from perception.errors import GraspkitError


def wrap_angle(a: np.ndarray | float) -> np.ndarray | float:
    """Radians -> [-pi/2, pi/2): a grasp and its half-turn are the same grasp."""
    return (np.asarray(a) + np.pi / 2) % np.pi - np.pi / 2


def rect_to_grasp(corners: np.ndarray) -> tuple[float, float, float, float, float]:
    """(4, 2) corners (x, y) -> (cx, cy, angle rad, length = |c1 - c0|, jaw = |c2 - c1|)."""
    c = np.asarray(corners, dtype=np.float64)
    dx, dy = c[1] - c[0]
    return (float(c[:, 0].mean()), float(c[:, 1].mean()), float(wrap_angle(np.arctan2(-dy, dx))),
            float(np.hypot(dx, dy)), float(np.linalg.norm(c[2] - c[1])))


def grasp_to_rect(cx: float, cy: float, angle: float, length: float, jaw: float) -> np.ndarray:
    """The inverse of `rect_to_grasp`: (4, 2) corners, corner 0 -> 1 along the opening."""
    u = np.array([np.cos(angle), -np.sin(angle)]) * length / 2  # along the opening (y down)
    v = np.array([np.sin(angle), np.cos(angle)]) * jaw / 2  # along the jaws
    c = np.array([cx, cy])
    return np.stack([c - u - v, c + u - v, c + u + v, c - u + v])


def transform_rects(rects: np.ndarray, M: np.ndarray) -> np.ndarray:
    """(R, 4, 2) corners through a 2x3 affine map."""
    rects = np.asarray(rects, dtype=np.float64).reshape(-1, 4, 2)
    return rects @ M[:, :2].T + M[:, 2]


def render_maps(rects: np.ndarray, size: tuple[int, int], width_norm: float) -> np.ndarray:
    """(4, H, W) float32 training maps [quality, cos 2θ, sin 2θ, opening / width_norm] from the
    positive rectangles (R, 4, 2) in the map's pixels. Where rectangles overlap, the later one wins."""
    h, w = size
    maps = np.zeros((4, h, w), dtype=np.float32)
    mask = np.zeros((h, w), dtype=np.uint8)
    for r in np.asarray(rects, dtype=np.float64).reshape(-1, 4, 2):
        cx, cy, a, length, jaw = rect_to_grasp(r)
        inner = grasp_to_rect(cx, cy, a, length / 3, jaw)  # the middle third along the opening
        mask[:] = 0
        cv2.fillPoly(mask, [np.round(inner * 16).astype(np.int32)], 1, lineType=cv2.LINE_8, shift=4)
        on = mask.astype(bool)
        maps[0][on] = 1.0
        maps[1][on] = np.cos(2 * a)
        maps[2][on] = np.sin(2 * a)
        maps[3][on] = length / width_norm
    return maps


def decode_grasps(maps: np.ndarray, k: int = 5, sigma: float = 2.0, min_distance: int = 10,
                  threshold: float = 0.1, width_norm: float = 1.0, jaw_ratio: float = 0.5) -> np.ndarray:
    """(4, H, W) predicted maps -> (n <= k, 6) grasps [x, y, angle rad, length, jaw, quality], best
    first: the local maxima of the Gaussian-filtered quality map at least `min_distance` apart and
    above `threshold` (the global maximum if none is); jaw = length x jaw_ratio, as GG-CNN draws
    its predicted rectangles."""
    from skimage.feature import peak_local_max

    maps = np.asarray(maps, dtype=np.float32)
    if maps.ndim != 3 or maps.shape[0] != 4:
        raise GraspkitError(f"grasp maps must be (4, H, W), got {maps.shape}")
    q = cv2.GaussianBlur(maps[0], (0, 0), sigma) if sigma > 0 else maps[0]
    cos2, sin2 = (cv2.GaussianBlur(m, (0, 0), sigma) if sigma > 0 else m for m in maps[1:3])
    width = cv2.GaussianBlur(maps[3], (0, 0), max(sigma / 2, 0.5)) if sigma > 0 else maps[3]
    peaks = peak_local_max(q, min_distance=max(int(min_distance), 1), threshold_abs=threshold, num_peaks=k,
                           exclude_border=False)
    if len(peaks) == 0:
        peaks = np.array([np.unravel_index(int(np.argmax(q)), q.shape)])
    out = []
    for r, c in peaks[:k]:
        length = max(float(width[r, c]) * width_norm, 1.0)
        out.append([float(c), float(r), float(wrap_angle(0.5 * np.arctan2(sin2[r, c], cos2[r, c]))), length,
                    length * jaw_ratio, float(q[r, c])])
    return np.array(out, dtype=np.float64)


def grasps_through(grasps: np.ndarray, M: np.ndarray) -> np.ndarray:
    """Grasps (n, 6) through the similarity 2x3 map M (uniform scale, rotation, translation,
    reflection): centres move, lengths scale, angles follow the opening edge."""
    out = np.array(grasps, dtype=np.float64).reshape(-1, 6)
    for g in out:
        cx, cy, a, length, jaw = rect_to_grasp(transform_rects(grasp_to_rect(*g[:5]), M)[0])
        g[:5] = cx, cy, a, length, jaw
    return out


def invert_affine(M: np.ndarray) -> np.ndarray:
    return cv2.invertAffineTransform(np.asarray(M, dtype=np.float64))
