"""3D grasp typing: seen- and unseen-object accuracy of grasp-type classifiers on
reconstructed partial clouds of rendered YCB captures; per-type precision/recall (the paper's
Table 1 analogue), confusion matrices, registration error figures, export."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from omegaconf import DictConfig

from evaluation.classification import confusion, mean_std, per_class_precision_recall, plot_confusion
from graspkit.model_factory import ModelSpec
from graspkit.protocol_runner import class_predictions, run_protocol
from graspkit.report import Column, results_table, show

TASK = "shape3d"


# The README's table (scripts/readme_results.py): one row per model, a column per capture sweep
README_COLUMNS = [Column("eval/acc_seen", "accuracy, seen objects"), Column("eval/acc_unseen", "accuracy, unseen objects")]
README_VARIANT = ("data.capture.sweep_deg", "{}°")


class Shape3DTask:
    name = TASK

    def __init__(self, seen: dict | None = None, unseen: dict | None = None):
        from evaluation.protocols import SeenObjectSplits, UnseenObjectFolds

        self.seen = SeenObjectSplits(**dict(seen or {}))
        self.unseen = UnseenObjectFolds(**dict(unseen or {}))

    def cross_validate(self, model: ModelSpec, dm, protocol=None) -> dict:
        out = {}
        for key, proto in (("seen", self.seen), ("unseen", self.unseen)):
            results = run_protocol(model.make, dm.inputs, dm.labels, proto, groups=dm.groups,
                                   desc=f"{model.name} {key}", state=model.protocol_state(key))
            out[key] = (class_predictions(results, proto.n_repeats, len(dm.labels), len(dm.label_names)),
                        [r.split for r in results])
        return out

    def evaluate(self, results: dict, dm, out: Path, model_name: str) -> dict:
        metrics = {"eval/objects": int(len(set(dm.groups))), "eval/captures": int(len(dm.labels)),
                   "eval/captures_failed": len(dm.failed),
                   "registration/rot_err_deg_mean": float(np.mean(dm.rot_err_deg)),
                   "registration/trans_err_mm_mean": float(np.mean(dm.trans_err_mm)),
                   "registration/rot_err_deg_max": float(np.max(dm.rot_err_deg)),
                   "registration/trans_err_mm_max": float(np.max(dm.trans_err_mm))}
        rows = []
        for key, (pred, splits) in results.items():
            accs = [float((pred.predictions[s.repeat, s.test] == dm.labels[s.test]).mean()) for s in splits]
            metrics[f"eval/acc_{key}_mean"], metrics[f"eval/acc_{key}_std"] = mean_std(accs)
            matrix = confusion(dm.labels, pred.predictions, len(dm.label_names))
            precision, recall = per_class_precision_recall(matrix)
            for name, p, r in zip(dm.label_names, precision, recall):
                metrics[f"eval/{key}_precision_{name}"], metrics[f"eval/{key}_recall_{name}"] = float(p), float(r)
                rows.append([key, name, f"{p:.3f}", f"{r:.3f}", int(matrix[dm.label_names.index(name)].sum())])
            plot_confusion(matrix, dm.label_names, out / f"confusion_{key}.png", f"{model_name}: {key} objects")
        with open(out / "per_type.csv", "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["protocol", "grasp_type", "precision", "recall", "tested"])
            w.writerows(rows)
        return metrics

    # ------------------------------------------------------------------ export (graspkit.training.fit_and_export)
    export_io = ("points", "probabilities")  # the ONNX graph's input and output names

    def final_data(self, dm, cfg: DictConfig):
        return dm.inputs, dm.labels

    def export_metadata(self, dm, cfg: DictConfig) -> dict:
        """The labels with the capture, registration, segmentation and sampling predict repeats."""
        return {"label_names": dm.label_names, "n_points": dm.n_points, "keep_scale": dm.keep_scale,
                "point_scale": dm.point_scale, "sample_seed": int(dm.seed),
                "capture": dict(vars(dm.capture)), "registration": dict(vars(dm.registration)),
                "segmentation": dict(vars(dm.segmentation)), "data": {"name": dm.name, "captures": int(len(dm.labels))}}

    def print_report(self, metrics: dict, model_name: str, paper: dict, out: Path) -> None:
        table = results_table(f"3D grasp types: {model_name} ({metrics['eval/objects']} objects, {metrics['eval/captures']} captures)")
        for key in ("seen", "unseen"):
            ref = paper.get(f"eval/acc_{key}_mean")
            table.add_row(f"accuracy, {key} objects", f"{metrics[f'eval/acc_{key}_mean']:.3f} ± {metrics[f'eval/acc_{key}_std']:.3f}",
                          "" if ref is None else f"{ref:.3f}")
        table.add_row("registration error (mean)", f"{metrics['registration/rot_err_deg_mean']:.2f} deg, "
                      f"{metrics['registration/trans_err_mm_mean']:.2f} mm", "")
        show(table, out)


def readme_comparisons(jobs: list[dict]) -> list[str]:
    """The line under the README's table: the registration error of consecutive views against
    the renderer's ground truth, per capture sweep (the same captures feed every model)."""
    parts = {}
    for j in jobs:
        sweep = dict(o.split("=", 1) for o in j.get("overrides", []) if "=" in o).get("data.capture.sweep_deg")
        m = j["metrics"]
        if sweep not in parts and "registration/rot_err_deg_mean" in m:
            parts[sweep] = f"{m['registration/rot_err_deg_mean']:.2f}° / {m['registration/trans_err_mm_mean']:.2f} mm at {sweep}°"
    return [f"- Registration error of consecutive views (against the renderer's ground truth): {', '.join(parts.values())}."] if parts else []

