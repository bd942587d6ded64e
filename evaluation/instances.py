"""Instance-segmentation metrics of unseen-object segmentation on table tops, as UOIS-Net
(Xie et al., T-RO 2021) reports them on OCID / OSD:

- overlap precision, recall and F-measure: predicted and true instances are matched one to one
  by the Hungarian algorithm on their pairwise F-measure; precision = matched overlap pixels /
  all predicted object pixels, recall = matched overlap pixels / all true object pixels;
- the same on boundary pixels, a boundary pixel counting as matched when it lies within
  `tolerance` pixels of the matched instance's boundary;
- the share of true objects whose match has IoU >= 0.75;
- spurious objects: predicted instances matched to no true one.

Masks are label images (0 = background, 1..K = instances) or lists of boolean masks.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.ndimage import binary_dilation
from scipy.optimize import linear_sum_assignment
from skimage.morphology import disk
from skimage.segmentation import find_boundaries


@dataclass
class InstanceScores:
    overlap_p: float
    overlap_r: float
    overlap_f: float
    boundary_p: float
    boundary_r: float
    boundary_f: float
    iou75: float  # share of true objects matched with IoU >= 0.75
    spurious: int  # predicted objects matched to no true object
    objects: int  # true objects
    found: int  # predicted objects

    def as_dict(self) -> dict:
        return asdict(self)


def as_masks(labels_or_masks, shape=None) -> list[np.ndarray]:
    """A label image or a list of boolean masks -> a list of non-empty boolean masks."""
    if isinstance(labels_or_masks, np.ndarray) and labels_or_masks.ndim == 2 and labels_or_masks.dtype != bool:
        ids = [i for i in np.unique(labels_or_masks) if i != 0]
        return [labels_or_masks == i for i in ids]
    masks = [np.asarray(m, bool) for m in labels_or_masks]
    if shape is not None and any(m.shape != tuple(shape) for m in masks):
        raise ValueError("every mask must have the image's shape")
    return [m for m in masks if m.any()]


def _f(p: np.ndarray, r: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(p + r > 0, 2 * p * r / (p + r), 0.0)


def _match(pred: list[np.ndarray], true: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hungarian matching on pairwise F: (pred indices, true indices, overlap pixels per pair)."""
    inter = np.array([[np.logical_and(p, t).sum() for t in true] for p in pred], dtype=float).reshape(len(pred), len(true))
    sizes_p = np.array([p.sum() for p in pred], dtype=float)[:, None]
    sizes_t = np.array([t.sum() for t in true], dtype=float)[None, :]
    f = _f(inter / np.maximum(sizes_p, 1), inter / np.maximum(sizes_t, 1))
    rows, cols = linear_sum_assignment(-f) if f.size else (np.zeros(0, int), np.zeros(0, int))
    keep = inter[rows, cols] > 0  # a pair with no common pixel is not a match
    return rows[keep], cols[keep], inter[rows[keep], cols[keep]]


def _prf(matched: float, predicted: float, true: float) -> tuple[float, float, float]:
    p = matched / predicted if predicted else (1.0 if not true else 0.0)
    r = matched / true if true else (1.0 if not predicted else 0.0)
    return p, r, float(_f(np.array(p), np.array(r)))


def score(pred, true, tolerance: int = 2) -> InstanceScores:
    """One scene's scores; `pred`, `true` as in `as_masks`."""
    pred, true = as_masks(pred), as_masks(true)
    rows, cols, overlap = _match(pred, true)
    op, orr, of = _prf(overlap.sum(), sum(p.sum() for p in pred), sum(t.sum() for t in true))
    edges_p = [find_boundaries(p, mode="inner") for p in pred]
    edges_t = [find_boundaries(t, mode="inner") for t in true]
    near = disk(tolerance)
    hit_p = sum(np.logical_and(edges_p[i], binary_dilation(edges_t[j], structure=near)).sum() for i, j in zip(rows, cols))
    hit_t = sum(np.logical_and(edges_t[j], binary_dilation(edges_p[i], structure=near)).sum() for i, j in zip(rows, cols))
    n_ep, n_et = sum(e.sum() for e in edges_p), sum(e.sum() for e in edges_t)
    bp = hit_p / n_ep if n_ep else (1.0 if not n_et else 0.0)
    br = hit_t / n_et if n_et else (1.0 if not n_ep else 0.0)
    union = np.array([np.logical_or(pred[i], true[j]).sum() for i, j in zip(rows, cols)], dtype=float)
    good = int((overlap / np.maximum(union, 1) >= 0.75).sum()) if len(rows) else 0
    return InstanceScores(op, orr, of, float(bp), float(br), float(_f(np.array(bp), np.array(br))),
                          good / len(true) if true else 1.0, len(pred) - len(rows), len(true), len(pred))


def average(scores: list[InstanceScores]) -> dict:
    """Per-scene scores averaged (the UOIS papers' convention), spurious objects per scene."""
    if not scores:
        raise ValueError("no scenes to average")
    keys = [k for k in InstanceScores.__dataclass_fields__ if k not in ("objects", "found")]
    out = {k: float(np.mean([getattr(s, k) for s in scores])) for k in keys}
    out["scenes"] = len(scores)
    return out


FAILURES = ("robot_kept", "off_table_kept", "splits", "merges", "missed_flat")


def kept_kind(mask: np.ndarray, surface: np.ndarray, surfaces: dict | None = None) -> str | None:
    """"robot" if most of a predicted object is robot (a hanging gripper or arm), "off_table" if
    most of it is what stands beyond the table or the floor, else None. `surface` is the render's
    per-pixel kind (perception.clutter.SURFACES)."""
    from perception.clutter import SURFACES

    s = surfaces or SURFACES
    area = int(mask.sum())
    kinds = np.bincount(surface[mask], minlength=max(s.values()) + 1)
    if kinds[s["robot"]] > area / 2:
        return "robot"
    if kinds[s["structure"]] + kinds[s["floor"]] > area / 2:
        return "off_table"
    return None


def best_iou(masks: list[np.ndarray], true: np.ndarray) -> float:
    """The IoU of the prediction that best matches one true object (0 without predictions)."""
    return max((float((m & true).sum() / (m | true).sum()) for m in masks), default=0.0)


def failures(pred, labels: np.ndarray, surface: np.ndarray, heights: list[float], flat: float = 0.015,
             surfaces: dict | None = None) -> dict:
    """Counts of one scene's failure kinds (the clutter issue's list): predicted objects that
    are mostly robot (a hanging gripper or arm: `robot_kept`) or mostly what stands beyond the
    table or the floor (`off_table_kept`); true objects cut into 2+ predictions that each lie
    mostly inside it and cover >= 10 % of it (`splits`); predictions that hold >= 25 % of each
    of 2+ true objects (`merges`); true objects under `flat` metres tall whose best prediction
    has IoU < 0.5 (`missed_flat`). `surface` is the render's per-pixel kind
    (perception.clutter.SURFACES)."""
    from perception.clutter import SURFACES

    s = surfaces or SURFACES
    masks = as_masks(pred, labels.shape)
    ids = [int(k) for k in np.unique(labels) if k > 0]
    true = [labels == k for k in ids]
    out = dict.fromkeys(FAILURES, 0)
    inter = np.array([[int((m & t).sum()) for t in true] for m in masks]).reshape(len(masks), len(true))
    for i, m in enumerate(masks):
        kind = kept_kind(m, surface, s)
        if kind is not None:
            out[f"{kind}_kept"] += 1
        if len(true) and (inter[i] >= 0.25 * np.array([t.sum() for t in true])).sum() >= 2:
            out["merges"] += 1
    for j, (k, t) in enumerate(zip(ids, true)):
        size = int(t.sum())
        parts = [i for i, m in enumerate(masks) if inter[i, j] > 0.5 * m.sum() and inter[i, j] >= 0.1 * size]
        out["splits"] += int(len(parts) >= 2)
        if heights is not None and heights[k - 1] < flat:
            out["missed_flat"] += int(best_iou(masks, t) < 0.5)
    return out
