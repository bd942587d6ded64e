"""Metrics of the purpose-map task (paper Tables II and III) and the UMD benchmark's
weighted F-measure.

- Purpose-detection error (Table II): the share of wrong one-vs-all decisions, over every
  (test image, purpose) pair of a category; the paper's 22.22 % = 14 of 63 decisions is this.
- Grasp-cell FP and FN rates (Table III): on the grid, FP rate = FP / (FP + TN) and FN rate =
  FN / (FN + TP), per (test image, true purpose with a grasp map), averaged per category.
- The grasp-map threshold: the paper "thresholds the values on each grid" without saying how.
  Beside the fixed rule (0.5 of each map's maximum), `balanced_threshold` picks, on a round's
  training images only, the threshold at which the mean FP and FN rates are equal; cell-level
  average precision per map (`map_average_precision`) is the threshold-free figure.
- Weighted F-measure F^w_beta (Margolin, Zelnik-Manor, Tal, CVPR 2014) of a continuous map
  against a binary ground truth, beta = 1 as the UMD benchmark reports it.
"""

from __future__ import annotations

import cv2
import numpy as np
from scipy import ndimage
from sklearn.metrics import average_precision_score, f1_score

THRESHOLDS = np.round(np.linspace(0.01, 0.99, 99), 2)  # the candidates balanced_threshold tries


def purpose_errors(true: np.ndarray, pred: np.ndarray) -> np.ndarray:
    """(N,) share of wrong decisions per image over the P purposes."""
    return (np.asarray(true, bool) != np.asarray(pred, bool)).mean(axis=1)


def cell_rates(true: np.ndarray, pred: np.ndarray) -> tuple[float, float]:
    """FP rate and FN rate of a binary grid against the ground truth (NaN when undefined)."""
    t, p = np.asarray(true, bool), np.asarray(pred, bool)
    negatives, positives = (~t).sum(), t.sum()
    fp = float((p & ~t).sum() / negatives) if negatives else float("nan")
    fn = float((~p & t).sum() / positives) if positives else float("nan")
    return fp, fn


def mean_rates(truths: list[np.ndarray], scores: list[np.ndarray], thresholds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean FP and FN rates over maps (truth grid, normalised score grid) at each threshold:
    two (len(thresholds),) arrays."""
    fp = np.full((len(truths), len(thresholds)), np.nan)
    fn = np.full_like(fp, np.nan)
    for i, (t, s) in enumerate(zip(truths, scores)):
        t = np.asarray(t, bool).ravel()
        decided = np.asarray(s).ravel()[None, :] >= np.asarray(thresholds)[:, None]  # (T, cells)
        if (~t).any():
            fp[i] = (decided & ~t).sum(axis=1) / (~t).sum()
        if t.any():
            fn[i] = (~decided & t).sum(axis=1) / t.sum()
    return np.nanmean(fp, axis=0), np.nanmean(fn, axis=0)


def balanced_threshold(truths: list[np.ndarray], scores: list[np.ndarray], thresholds: np.ndarray = THRESHOLDS) -> float:
    """The threshold (of THRESHOLDS) where the mean FP and FN rates over these maps are closest
    to equal (the equal-error rule); the lower one on a tie."""
    fp, fn = mean_rates(truths, scores, thresholds)
    return float(thresholds[int(np.argmin(np.abs(fp - fn)))])


def map_average_precision(truth: np.ndarray, score: np.ndarray) -> float:
    """Cell-level average precision of one map (NaN when the map has no grasp cell)."""
    t = np.asarray(truth, bool).ravel()
    if not t.any():
        return float("nan")
    return float(average_precision_score(t, np.asarray(score, np.float64).ravel()))


def f1_binary(true: np.ndarray, pred: np.ndarray) -> float:
    """F1 of binary decisions; 1.0 when neither truth nor prediction has a positive."""
    return float(f1_score(np.asarray(true, bool).ravel(), np.asarray(pred, bool).ravel(), zero_division=1.0))


def to_grid(maps: np.ndarray, cols: int, rows: int) -> np.ndarray:
    """(..., H, W) probability maps -> (..., rows, cols) by area averaging (the paper's grid)."""
    if maps.shape[-2:] == (rows, cols):
        return maps
    flat = maps.reshape(-1, *maps.shape[-2:])
    out = np.stack([cv2.resize(m.astype(np.float32), (cols, rows), interpolation=cv2.INTER_AREA) for m in flat])
    return out.reshape(*maps.shape[:-2], rows, cols)


def normalise(grid: np.ndarray) -> np.ndarray:
    """A map divided by its maximum (the paper's normalised probability map)."""
    peak = grid.max(axis=(-2, -1), keepdims=True)
    return grid / np.where(peak > 0, peak, 1.0)


def table_ii(cats, err, model_name) -> str:
    """Markdown: purpose-detection error (%) per category (rows) and round (columns)."""
    header = ["category"] + [f"round {r + 1}" for r in range(err.shape[1])] + ["average"]
    lines = [f"**Table II analogue ({model_name}): purpose-detection error (%)** — paper average 13.83", "",
             "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for c, cat in enumerate(cats):
        lines.append("| " + " | ".join([cat] + [f"{v:.2f}" for v in err[c]] + [f"{np.nanmean(err[c]):.2f}"]) + " |")
    avg = np.nanmean(err, axis=0)
    lines.append("| " + " | ".join(["**average**"] + [f"{v:.2f}" for v in avg] + [f"{avg.mean():.2f}"]) + " |")
    return "\n".join(lines) + "\n"


def table_iii(cats, fp, fn, model_name, rule: str = "0.5 of each map's maximum") -> str:
    """Markdown: grasp-cell FP and FN rates (%) per category, averaged over rounds."""
    lines = [f"**Table III analogue ({model_name}, threshold: {rule}): grasp-cell FP and FN rates (%)** — "
             "paper averages FP 11.00, FN 10.47", "",
             "| category | FP rate | FN rate |", "|---|---|---|"]
    for c, cat in enumerate(cats):
        if np.isfinite(fp[c]).any():
            lines.append(f"| {cat} | {np.nanmean(fp[c]):.2f} | {np.nanmean(fn[c]):.2f} |")
        else:
            lines.append(f"| {cat} | — | — |")
    lines.append(f"| **average** | {np.nanmean(np.nanmean(fp, axis=0)):.2f} | {np.nanmean(np.nanmean(fn, axis=0)):.2f} |")
    lines.append("\n— : no grasp map for that category (UMD marks no grasp region on bowls).")
    return "\n".join(lines) + "\n"


def _gaussian_kernel(size: int = 7, sigma: float = 5.0) -> np.ndarray:
    ax = np.arange(size) - (size - 1) / 2
    g = np.exp(-(ax[:, None] ** 2 + ax[None, :] ** 2) / (2 * sigma ** 2))
    return g / g.sum()


def weighted_f_measure(pred: np.ndarray, gt: np.ndarray, beta2: float = 1.0) -> float:
    """F^w_beta of a map in [0, 1] against a binary mask (Margolin et al. 2014):
    errors are spread by a Gaussian (7 x 7, sigma 5) towards the nearest foreground pixel,
    pixels far from the foreground weigh more (1 + the distance-dependent 1 - 0.5^(d/5)), and
    the weighted precision and recall give F = (1 + b^2) P R / (b^2 P + R). An empty ground
    truth gives 1 when the map is (near) empty, else 0."""
    gt = np.asarray(gt, bool)
    pred = np.clip(np.asarray(pred, np.float64), 0.0, 1.0)
    if not gt.any():
        return float(pred.max() < 0.5)
    error = np.abs(pred - gt)
    dist, (iy, ix) = ndimage.distance_transform_edt(~gt, return_indices=True)
    # background pixels take the error of their nearest foreground pixel before smoothing
    et = error.copy()
    et[~gt] = error[iy[~gt], ix[~gt]]
    ea = ndimage.convolve(et, _gaussian_kernel(), mode="constant", cval=0.0)
    min_e = error.copy()
    use = gt & (ea < error)
    min_e[use] = ea[use]
    weight = np.ones_like(error)
    weight[~gt] = 2.0 - np.exp(np.log(0.5) / 5.0 * dist[~gt])
    ew = min_e * weight
    tpw = gt.sum() - ew[gt].sum()
    fpw = ew[~gt].sum()
    recall = 1.0 - ew[gt].mean()
    precision = tpw / (np.finfo(float).eps + tpw + fpw)
    return float((1 + beta2) * recall * precision / (np.finfo(float).eps + recall + beta2 * precision))
