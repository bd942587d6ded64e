"""The purpose paper's shape-context descriptor (Sec. III-A; Belongie et al. 2002), one per image:

1. Canny edges of the gray image (resized to a fixed working size first);
2. a seeded random sample of `n_points` edge points (all of them when there are fewer);
3. their centroid, the origin of a polar frame;
4. the polar axis from the centroid to the farthest sampled point (rotation invariance);
5. a log-polar histogram of the sampled points: `r_bins` log-distance bins between
   `r_inner` and `r_outer` times the mean distance (scale invariance, Belongie's 1/8..2)
   by `theta_bins` angle bins, normalised to proportions (sums to 1): 5 x 12 = 60-d.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from perception.errors import GraspkitError


@dataclass
class ShapeContext:
    n_points: int = 1000
    r_bins: int = 5
    theta_bins: int = 12
    r_inner: float = 0.125
    r_outer: float = 2.0
    # Canny thresholds; null = automatic, as MATLAB's edge(I,'canny'): the high threshold leaves
    # `not_edge_fraction` of the gradient magnitudes below it, low = 0.4 x high. Automatic
    # thresholds follow the image's contrast, so a rescaled image keeps its edges.
    canny_low: float | None = None
    canny_high: float | None = None
    not_edge_fraction: float = 0.95
    blur: int = 3  # Gaussian kernel before Canny (0 = none)
    work_side: int = 256  # images are resized to this longer side first, so Canny sees one scale
    seed: int = 0

    @property
    def dim(self) -> int:
        return self.r_bins * self.theta_bins

    def edge_points(self, rgb: np.ndarray) -> np.ndarray:
        gray = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY) if rgb.ndim == 3 else rgb
        if self.work_side:
            s = self.work_side / max(gray.shape)
            gray = cv2.resize(gray, (max(1, round(gray.shape[1] * s)), max(1, round(gray.shape[0] * s))),
                              interpolation=cv2.INTER_AREA if s < 1 else cv2.INTER_LINEAR)
        if self.blur:
            gray = cv2.GaussianBlur(gray, (self.blur, self.blur), 0)
        low, high = self.canny_low, self.canny_high
        if high is None:
            gx = cv2.Sobel(gray, cv2.CV_32F, 1, 0, ksize=3)
            gy = cv2.Sobel(gray, cv2.CV_32F, 0, 1, ksize=3)
            high = max(float(np.percentile(np.hypot(gx, gy), 100 * self.not_edge_fraction)), 1.0)
            low = 0.4 * high if low is None else low
        rows, cols = np.nonzero(cv2.Canny(gray, low, high, L2gradient=True))
        return np.column_stack([cols, rows]).astype(np.float64)

    def from_points(self, points: np.ndarray) -> np.ndarray:
        if len(points) < 2:
            raise GraspkitError("shape context needs at least 2 edge points (the image has no edges)")
        rng = np.random.default_rng(self.seed)
        if len(points) > self.n_points:
            points = points[rng.choice(len(points), self.n_points, replace=False)]
        d = points - points.mean(axis=0)
        r = np.hypot(d[:, 0], d[:, 1])
        if r.max() <= 0:
            raise GraspkitError("shape context: all edge points coincide")
        far = d[np.argmax(r)]
        # Angles measured from the polar axis (image y down; the sense is fixed, so a rotated
        # image gives the same histogram up to sampling).
        theta = (np.arctan2(d[:, 1], d[:, 0]) - np.arctan2(far[1], far[0])) % (2 * np.pi)
        rn = r / r.mean()
        edges = np.logspace(np.log10(self.r_inner), np.log10(self.r_outer), self.r_bins + 1)
        r_idx = np.clip(np.searchsorted(edges, rn, side="right") - 1, 0, self.r_bins - 1)
        t_idx = np.minimum((theta / (2 * np.pi) * self.theta_bins).astype(int), self.theta_bins - 1)
        hist = np.bincount(r_idx * self.theta_bins + t_idx, minlength=self.dim).astype(np.float64)
        return hist / hist.sum()

    def __call__(self, rgb: np.ndarray) -> np.ndarray:
        return self.from_points(self.edge_points(rgb))
