"""Object segmentation on a plain table: the paper's edge-based pipeline (Sec. II-A), and a
depth-based variant for textured tables when a depth image is available.

Faithful pipeline (every parameter is a field):
  1. Sobel gradient magnitude of the gray image; binary edges above an automatic threshold
     (MATLAB `edge(I,'sobel')`: sqrt(4 * mean(|grad|^2)), times `fudge` as in MATLAB's
     cell-detection example that the paper follows).
  2. Dilation with a vertical and a horizontal line structuring element (`line_length` px).
  3. Hole filling.
  4. Morphological opening with a disk (`disk_radius` px).
  5. 8-connected components; components smaller than the area threshold are noise.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np
from scipy import ndimage
from skimage.segmentation import clear_border

from perception.errors import GraspkitError


@dataclass
class Instance:
    mask: np.ndarray  # HxW bool
    bbox: tuple[int, int, int, int]  # x, y, width, height (pixels)
    area: int


@dataclass
class Segmentation:
    instances: list[Instance]
    stages: dict[str, np.ndarray] = field(default_factory=dict)  # intermediate binary images (paper Fig. 1)


def _components(binary: np.ndarray, min_area: float, max_objects: int) -> list[Instance]:
    count, labels, stats, _ = cv2.connectedComponentsWithStats(binary.astype(np.uint8), connectivity=8)
    keep = [i for i in range(1, count) if stats[i, cv2.CC_STAT_AREA] >= min_area]
    keep.sort(key=lambda i: -stats[i, cv2.CC_STAT_AREA])
    out = []
    for i in keep[:max_objects]:
        x, y, w, h, a = (int(v) for v in stats[i])
        out.append(Instance(labels == i, (x, y, w, h), a))
    # Reading order (top-to-bottom, left-to-right by centroid row band) so labels 1..N are stable.
    out.sort(key=lambda inst: (inst.bbox[1] + inst.bbox[3] / 2, inst.bbox[0]))
    return out


def _line(length: int, vertical: bool) -> np.ndarray:
    return np.ones((length, 1) if vertical else (1, length), np.uint8)


def _disk(radius: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))


@dataclass
class EdgeSegmenter:
    """The paper's segmentation. `blur_sigma` > 0 smooths before the gradient (not in the paper;
    0 = faithful); `clear_border` drops components touching the image border (MATLAB example's
    imclearborder, not in the paper)."""

    fudge: float = 0.5
    line_length: int = 3
    disk_radius: int = 2
    min_area: int = 100
    min_area_fraction: float = 0.002
    max_objects: int = 50
    blur_sigma: float = 0.0
    clear_border: bool = False
    keep_stages: bool = False

    def edges(self, gray: np.ndarray) -> np.ndarray:
        g = gray.astype(np.float32) / 255.0
        if self.blur_sigma > 0:
            g = cv2.GaussianBlur(g, (0, 0), self.blur_sigma)
        # MATLAB's Sobel kernels are scaled by 1/8; the threshold is relative, so this only
        # matters for reading the stages.
        gx = cv2.Sobel(g, cv2.CV_32F, 1, 0, ksize=3, scale=1 / 8)
        gy = cv2.Sobel(g, cv2.CV_32F, 0, 1, ksize=3, scale=1 / 8)
        mag2 = gx * gx + gy * gy
        threshold = self.fudge * np.sqrt(4.0 * float(mag2.mean()))
        return np.sqrt(mag2) > threshold

    def __call__(self, rgb: np.ndarray, depth: np.ndarray | None = None, K: np.ndarray | None = None) -> Segmentation:
        gray = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
        stages = {}
        edges = self.edges(gray)
        dilated = cv2.dilate(cv2.dilate(edges.astype(np.uint8), _line(self.line_length, True)),
                             _line(self.line_length, False))
        filled = ndimage.binary_fill_holes(dilated).astype(np.uint8)
        if self.clear_border:
            filled = clear_border(filled > 0).astype(np.uint8)
        opened = cv2.morphologyEx(filled, cv2.MORPH_OPEN, _disk(self.disk_radius))
        if self.keep_stages:
            stages = {"edges": edges, "dilated": dilated > 0, "filled": filled > 0, "opened": opened > 0}
        min_area = max(self.min_area, self.min_area_fraction * gray.size)
        return Segmentation(_components(opened > 0, min_area, self.max_objects), stages)


@dataclass
class DepthSegmenter:
    """Beyond the paper, for textured tables (wood grain defeats any edge threshold): fit the
    table plane to the depth image by RANSAC, keep pixels between `min_height` and `max_height`
    above it, open with a disk and take connected components. Needs a depth image and K."""

    min_height: float = 0.012  # metres above the table plane
    max_height: float = 0.5
    plane_distance: float = 0.008  # RANSAC inlier distance (m)
    ransac_iterations: int = 500
    disk_radius: int = 3
    close_radius: int = 9  # closes rings such as a bowl's rim around its low inner bottom
    min_area: int = 400
    min_area_fraction: float = 0.002
    max_objects: int = 20
    seed: int = 0
    keep_stages: bool = False

    def __call__(self, rgb: np.ndarray, depth: np.ndarray | None = None, K: np.ndarray | None = None) -> Segmentation:
        if depth is None or K is None:
            raise GraspkitError("segmentation variant 'depth' needs a depth image and intrinsics (an RGB-D .npz capture)")
        from perception.cloud_segmentation import SegmentationConfig, table_plane
        from perception.geometry import backproject

        points = backproject(depth, K)  # HxWx3, NaN where no reading
        valid = np.isfinite(points[..., 2])
        plane = table_plane(points[valid], SegmentationConfig(plane_distance=self.plane_distance,
                                                              plane_iterations=self.ransac_iterations, seed=self.seed))
        height = np.full(depth.shape, np.nan, np.float32)
        height[valid] = points[valid] @ plane[:3] + plane[3]
        with np.errstate(invalid="ignore"):
            above = (height > self.min_height) & (height < self.max_height)
        opened = cv2.morphologyEx(above.astype(np.uint8), cv2.MORPH_OPEN, _disk(self.disk_radius))
        closed = cv2.morphologyEx(opened, cv2.MORPH_CLOSE, _disk(self.close_radius)) if self.close_radius else opened
        filled = ndimage.binary_fill_holes(closed)
        stages = {"above_plane": above, "opened": filled} if self.keep_stages else {}
        min_area = max(self.min_area, self.min_area_fraction * depth.size)
        return Segmentation(_components(filled, min_area, self.max_objects), stages)


def crop(rgb: np.ndarray, inst: Instance, margin: float = 0.1, mask_background: bool = False) -> np.ndarray:
    """The object's bounding box plus a relative margin (optionally with the background
    whitened), the input the classifiers see."""
    x, y, w, h = inst.bbox
    mx, my = int(round(margin * w)), int(round(margin * h))
    x0, y0 = max(0, x - mx), max(0, y - my)
    x1, y1 = min(rgb.shape[1], x + w + mx), min(rgb.shape[0], y + h + my)
    out = rgb[y0:y1, x0:x1].copy()
    if mask_background:
        out[~inst.mask[y0:y1, x0:x1]] = 255
    return out
