"""Planar grasp detection on Cornell: image-wise k-fold CV of grasp-map nets, the rectangle
metric (top-1 and any of the top-k), per-fold figures, overlays of hits and misses, export."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from omegaconf import DictConfig

from evaluation.classification import mean_std
from evaluation.grasp2d import image_hits
from graspkit.model_factory import ModelSpec
from graspkit.protocol_runner import SplitOutputs, run_protocol
from graspkit.report import Column, results_table, show
from perception.draw import draw_grasps
from perception.grasp2d import decode_grasps, grasps_through, invert_affine, rect_to_grasp

TASK = "grasp2d"


# The README's table (scripts/readme_results.py): one row per model
README_COLUMNS = [Column("eval/acc_top1", "top-1 rectangle accuracy"), Column("eval/acc_top5", "any of the top 5")]


class Grasp2DTask:
    name = TASK

    def __init__(self, top_k: int = 5, sigma: float = 1.0, min_distance: int = 10, threshold: float = 0.1,
                 jaw_ratio: float | None = None, max_angle_deg: float = 30.0, min_iou: float = 0.25, overlays: int = 8,
                 collapse_share: float = 0.5):
        self.collapse_share = float(collapse_share)
        self.jaw_ratio = None if jaw_ratio is None else float(jaw_ratio)
        self.decode = {"k": int(top_k), "sigma": float(sigma), "min_distance": int(min_distance),
                       "threshold": float(threshold), "jaw_ratio": self.jaw_ratio or 0.5}
        self.rule = {"max_angle_deg": float(max_angle_deg), "min_iou": float(min_iou)}
        self.overlays = int(overlays)

    def jaw_ratio_of(self, rects) -> float:
        """The predicted rectangles' jaw / opening: the configured number, or the median over the
        given (training) rectangles, since the nets predict the opening only."""
        if self.jaw_ratio is not None:
            return self.jaw_ratio
        g = np.array([rect_to_grasp(r) for rs in rects for r in rs])
        return float(np.median(g[:, 4] / np.maximum(g[:, 3], 1e-6)))

    def scored(self, fo: SplitOutputs, dm) -> tuple[np.ndarray, float]:
        """A fold's grasps (n, k, 6) with the jaw rule of its training rectangles applied."""
        ratio = self.jaw_ratio_of(dm.targets[fo.split.train])
        grasps = np.array(fo.outputs["grasps"], dtype=np.float64)
        grasps[..., 4] = grasps[..., 3] * ratio
        return grasps, ratio

    def grasps(self, maps: np.ndarray, frames: list[np.ndarray], width_norm: float) -> np.ndarray:
        """(N, 4, S, S) maps -> (N, k, 6) grasps in each image's own pixels (NaN rows: fewer peaks)."""
        out = np.full((len(maps), self.decode["k"], 6), np.nan)
        for i, (m, M) in enumerate(zip(maps, frames)):
            g = grasps_through(decode_grasps(m, width_norm=width_norm, **self.decode), invert_affine(M))
            out[i, : len(g)] = g
        return out

    # ------------------------------------------------------------------ protocol
    def cross_validate(self, model: ModelSpec, dm, protocol) -> list[SplitOutputs]:
        def predict_split(est, images) -> dict:
            return {"grasps": self.grasps(est.predict_outputs(images)["maps"], dm.frames(images), dm.width_norm)}

        return run_protocol(model.make, dm.inputs, dm.targets, protocol, groups=dm.groups,
                            predict_split=predict_split, desc=f"{model.name} folds", state=model.protocol_state())

    # ------------------------------------------------------------------ metrics
    def evaluate(self, folds: list[SplitOutputs], dm, out: Path, model_name: str) -> dict:
        k = self.decode["k"]
        rows, top1, topk, ratios = [], [], [], []
        for fo in folds:
            hits = []
            grasps, ratio = self.scored(fo, dm)
            ratios.append(ratio)
            for i, idx in enumerate(fo.split.test):
                g = grasps[i]
                g = g[np.isfinite(g).all(axis=1)]
                h1, hk = image_hits(g, dm.targets[idx], k=k, **self.rule)
                hits.append((h1, hk))
                best = g[0]
                rows.append([dm.names[idx], fo.split.fold, int(h1), int(hk), f"{best[0]:.1f}", f"{best[1]:.1f}",
                             f"{np.degrees(best[2]):.1f}", f"{best[3]:.1f}", f"{best[5]:.3f}"])
            top1.append(float(np.mean([h[0] for h in hits])))
            topk.append(float(np.mean([h[1] for h in hits])))
        metrics = {"eval/folds": len(folds), "eval/images": int(sum(len(f.split.test) for f in folds)),
                   "eval/top_k": k, "eval/jaw_ratio": float(np.mean(ratios))}
        metrics["eval/acc_top1_mean"], metrics["eval/acc_top1_std"] = mean_std(top1)
        metrics[f"eval/acc_top{k}_mean"], metrics[f"eval/acc_top{k}_std"] = mean_std(topk)
        for f, (a, b) in enumerate(zip(top1, topk)):
            metrics[f"eval/fold{f}_top1"], metrics[f"eval/fold{f}_top{k}"] = a, b
        out.mkdir(parents=True, exist_ok=True)
        with open(out / "per_image.csv", "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["image", "fold", "top1_hit", f"top{k}_hit", "x", "y", "angle_deg", "width_px", "quality"])
            w.writerows(sorted(rows))
        lines = [f"### {model_name}: per fold (image-wise, rectangle metric)", "",
                 "| fold | test images | top-1 | top-%d |" % k, "|---|---|---|---|"]
        lines += [f"| {f} | {len(fo.split.test)} | {a:.3f} | {b:.3f} |" for f, (fo, a, b) in enumerate(zip(folds, top1, topk))]
        (out / "tables.md").write_text("\n".join(lines) + "\n")
        if self.overlays:
            self._overlays(folds, dm, out / "overlays")
        return metrics

    def _overlays(self, folds: list[SplitOutputs], dm, folder: Path) -> None:
        """Up to `overlays` test images whose top grasp matched and as many that did not."""
        done = {True: 0, False: 0}
        for fo in folds:
            grasps, _ = self.scored(fo, dm)
            for i, idx in enumerate(fo.split.test):
                g = grasps[i]
                g = g[np.isfinite(g).all(axis=1)]
                hit = image_hits(g, dm.targets[idx], k=1, **self.rule)[0]
                if done[hit] >= self.overlays:
                    continue
                done[hit] += 1
                hits = [image_hits(gi[None], dm.targets[idx], k=1, **self.rule)[0] for gi in g]
                draw_grasps(dm.samples[idx].rgb, g, dm.targets[idx], folder / f"{'hit' if hit else 'miss'}_{dm.names[idx]}.png", hits)

    # ------------------------------------------------------------------ export
    # ------------------------------------------------------------------ export (graspkit.training.fit_and_export)
    nets_only = True  # grasp-map nets (a 'module' config)
    export_io = ("images", "maps")  # the ONNX graph's input and output names

    def final_data(self, dm, cfg: DictConfig):
        return dm.inputs, dm.targets

    def export_metadata(self, dm, cfg: DictConfig) -> dict:
        return {"label_names": ["grasp"], "image_height": dm.image_height, "crop": dm.crop,
                "width_norm": dm.width_norm, "in_channels": dm.in_channels,
                "decode": {**self.decode, "jaw_ratio": self.jaw_ratio_of(dm.targets)},
                "maps": ["quality", "cos2t", "sin2t", "width"],
                "data": {"name": dm.name, "images": len(dm.inputs), "use_depth": bool(dm.use_depth),
                         **(dm.card() if hasattr(dm, "card") else {})}}  # sim labels: their version and meshes

    def check_fit(self, est, X, y) -> str | None:
        """A collapsed net: its quality maps peak at one pixel whatever the image (GG-CNN2's
        final fit did: a corner pixel on every image, so no grasp anywhere near an object)."""
        return collapsed(est.predict_outputs(X)["maps"][:, 0], self.collapse_share)

    def print_report(self, metrics: dict, model_name: str, paper: dict, out: Path) -> None:
        k = metrics["eval/top_k"]
        table = results_table(f"Cornell grasps: {model_name} ({metrics['eval/folds']}-fold image-wise, "
                              f"{metrics['eval/images']} images)")
        for key, label in (("eval/acc_top1", "top-1 accuracy"), (f"eval/acc_top{k}", f"any of top-{k}")):
            ref = paper.get(f"{key}_mean")
            table.add_row(label, f"{metrics[f'{key}_mean']:.3f} ± {metrics[f'{key}_std']:.3f}",
                          "" if ref is None else f"{ref:.3f} (published, full dataset)")
        show(table, out, "per_image.csv, tables.md (per fold), overlays/")


def readme_comparisons(jobs: list[dict]) -> list[str]:
    """Per model: top-1 accuracy on each fold (the same folds for every model)."""
    lines = []
    for j in jobs:
        folds = [j["metrics"].get(f"eval/fold{f}_top1") for f in range(int(j["metrics"].get("eval/folds", 0)))]
        start = next((o.split("=", 1)[1] for o in j.get("overrides", []) if o.startswith("model.module.init_from=")), None)
        name = j["model"] + (f" from {Path(start).name}" if start and start != "null" else "")
        if folds and None not in folds:
            lines.append(f"- {name}: top-1 per fold " + " / ".join(f"{v:.2f}" for v in folds) + ".")
    if lines:
        lines.append("- Paper: published, whole Cornell dataset (885 images); ours: folder 01, RGB only.")
    return lines


def collapsed(quality: np.ndarray, share: float = 0.5) -> str | None:
    """Why (N, H, W) quality maps are degenerate, or None: more than `share` of the images peak
    at one and the same pixel (objects in a dataset lie in different places; a net that learned
    them peaks where each one is)."""
    peaks = quality.reshape(len(quality), -1).argmax(axis=1)
    pixel, count = np.unique(peaks, return_counts=True)
    top = int(count.argmax())
    if len(quality) > 1 and count[top] > share * len(quality):
        row, col = np.unravel_index(pixel[top], quality.shape[1:])
        return f"{count[top]} of {len(quality)} quality maps peak at pixel ({row}, {col})"
    return None
