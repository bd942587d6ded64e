"""Saxena-style multi-scale cell features (Saxena, Chung, Ng, NIPS 2005/2006), as used by the
purpose paper (Sec. IV) to predict grasp cells on a 64 x 48 grid.

Filters (17): on the Y channel of YCbCr, the 9 Laws' masks (outer products of L3 = [1 2 1],
E3 = [-1 0 1], S3 = [-1 2 -1]) and the 6 Nevatia-Babu 5x5 oriented edge masks (0, 30, ...,
150 deg); on Cb and Cr, the local-averaging Laws' mask L3'L3. Energy: the sum of absolute
filter responses over a cell. Scales: for each s in `scales` (default 1, 2, 4) the image is
averaged over s x s pixel blocks, filtered, the absolute responses are resized back
(bilinear), and summed per cell: 17 x 3 = 51 values per cell (Saxena's coarser scales see
the same cell through larger filters). Optionally log(1 + energy) (`log_energy`), which tames the heavy
tails for the linear model.

The image is first resized to (grid_cols * cell_px) x (grid_rows * cell_px), so every cell is
cell_px x cell_px pixels and the grid is exact.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

L3, E3, S3 = np.array([1.0, 2.0, 1.0]), np.array([-1.0, 0.0, 1.0]), np.array([-1.0, 2.0, -1.0])
LAWS = [np.outer(a, b) for a in (L3, E3, S3) for b in (L3, E3, S3)]  # LAWS[0] = L3'L3, local average
_NB = {
    0: [[-100, -100, 0, 100, 100]] * 5,
    30: [[-100, 32, 100, 100, 100], [-100, -78, 92, 100, 100], [-100, -100, 0, 100, 100],
         [-100, -100, -92, 78, 100], [-100, -100, -100, -32, 100]],
    60: [[100, 100, 100, 100, 100], [-32, 78, 100, 100, 100], [-100, -92, 0, 92, 100],
         [-100, -100, -100, -78, 32], [-100, -100, -100, -100, -100]],
    90: [[100] * 5, [100] * 5, [0] * 5, [-100] * 5, [-100] * 5],
    120: [[100, 100, 100, 100, 100], [100, 100, 100, 78, -32], [100, 92, 0, -92, -100],
          [32, -78, -100, -100, -100], [-100, -100, -100, -100, -100]],
    150: [[100, 100, 100, 32, -100], [100, 100, 92, -78, -100], [100, 100, 0, -100, -100],
          [100, 78, -92, -100, -100], [100, -32, -100, -100, -100]],
}
NEVATIA_BABU = [np.array(_NB[a], dtype=np.float64) / 100.0 for a in sorted(_NB)]
FILTERS_PER_SCALE = 17


def filter_bank() -> list[tuple[int, np.ndarray]]:
    """(channel of YCrCb as OpenCV orders it: 0 Y, 1 Cr, 2 Cb; kernel) for the 17 filters."""
    bank = [(0, k) for k in LAWS] + [(0, k) for k in NEVATIA_BABU]
    return bank + [(2, LAWS[0]), (1, LAWS[0])]  # Cb, then Cr


@dataclass
class CellFeatures:
    grid_cols: int = 64
    grid_rows: int = 48
    cell_px: int = 5
    scales: tuple = (1, 2, 4)
    log_energy: bool = True

    @property
    def dim(self) -> int:
        return FILTERS_PER_SCALE * len(self.scales)

    @property
    def size(self) -> tuple[int, int]:
        return self.grid_cols * self.cell_px, self.grid_rows * self.cell_px

    def _weights(self):
        import torch

        w = torch.zeros(FILTERS_PER_SCALE, 3, 5, 5)
        for i, (channel, kernel) in enumerate(filter_bank()):
            k = torch.as_tensor(kernel, dtype=torch.float32)
            pad = (5 - k.shape[0]) // 2
            w[i, channel, pad:pad + k.shape[0], pad:pad + k.shape[1]] = k
        return w

    def batch(self, images, chunk: int = 4) -> np.ndarray:
        """Features of many images, `chunk` at a time (small chunks stay in cache: measured
        twice as fast per image as one batch of 32)."""
        images = list(images)
        return np.concatenate([self._batch(images[i:i + chunk]) for i in range(0, len(images), chunk)])

    def _batch(self, images) -> np.ndarray:
        """(N, grid_rows, grid_cols, 17 * len(scales)) float32 for a list of RGB uint8 images.
        The bank runs as one 17-channel convolution (PyTorch; correlation like cv2.filter2D,
        reflect-101 borders); a scale s averages s x s pixel blocks first (exact: the working
        size is divisible by every scale, else the nearest block size is used)."""
        import torch
        import torch.nn.functional as F

        w, h = self.size
        ycc = np.stack([cv2.cvtColor(cv2.resize(im, (w, h), interpolation=cv2.INTER_AREA), cv2.COLOR_RGB2YCrCb)
                        for im in images]).astype(np.float32) / 255.0
        x = torch.from_numpy(ycc).permute(0, 3, 1, 2)
        weights = self._weights()
        out = []
        with torch.no_grad():
            for s in self.scales:
                level = x if s == 1 else F.avg_pool2d(x, int(s))
                energy = F.conv2d(F.pad(level, (2, 2, 2, 2), mode="reflect"), weights).abs_()
                if s != 1:
                    energy = F.interpolate(energy, size=(h, w), mode="bilinear", align_corners=False)
                out.append(F.avg_pool2d(energy, self.cell_px) * float(self.cell_px ** 2))  # sum per cell
            features = torch.cat(out, dim=1).permute(0, 2, 3, 1).numpy()
        return np.log1p(features) if self.log_energy else features

    def __call__(self, rgb: np.ndarray) -> np.ndarray:
        """(grid_rows, grid_cols, 17 * len(scales)) float32."""
        return self.batch([rgb])[0]


def cell_labels(mask: np.ndarray, grid_cols: int = 64, grid_rows: int = 48, min_fraction: float = 0.5) -> np.ndarray:
    """(grid_rows, grid_cols) bool: a cell is positive when at least `min_fraction` of it is
    covered by the mask (the mask resized to the grid by area averaging)."""
    cover = cv2.resize(mask.astype(np.float32), (grid_cols, grid_rows), interpolation=cv2.INTER_AREA)
    return cover >= min_fraction
