"""6-DoF grasps: the volumetric grasp net on held-out train scenes (VGN's validation figures: the
quality's accuracy, precision and recall at the executed grasps' voxels, and its average
precision), the orientation error of the successes, export. Success rates come from the physics
benchmark (python simulate.py planner=EXPORT ..., experiment=sim_vgn)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from omegaconf import DictConfig

from graspkit.model_factory import ModelSpec
from graspkit.protocol_runner import SplitOutputs, run_protocol
from graspkit.report import Column, results_table, show
from perception.grasp6d import DecodeConfig

TASK = "grasp6d"

README_COLUMNS = [Column("eval/accuracy", "quality accuracy"), Column("eval/precision", "precision"),
                  Column("eval/recall", "recall"), Column("eval/ap", "AP")]


def at_grasps(outputs: dict, targets) -> dict:
    """The outputs at each scene's executed grasps: quality, and for the successes the angle (deg)
    between the predicted orientation and the nearer of the grasp's two."""
    q, ang, lab = [], [], []
    for k, t in enumerate(targets):
        x, y, z = t.idx.T
        q.append(outputs["quality"][k, 0, x, y, z])
        lab.append(t.label)
        rot = outputs["rotation"][k][:, x, y, z].T
        pos = t.label > 0.5
        if pos.any():
            dots = np.abs(np.einsum("nj,nkj->nk", rot[pos], t.quats[pos])).max(1)
            ang.append(np.degrees(2 * np.arccos(np.clip(dots, -1.0, 1.0))))
    cat = lambda a: np.concatenate(a) if a else np.zeros(0)  # noqa: E731
    return {"quality": cat(q), "label": cat(lab), "angle_deg": cat(ang)}


class Grasp6DTask:
    name = TASK
    nets_only = True  # volumetric nets (a 'module' config)
    export_io = ("grids", ("quality", "rotation", "width"))  # the ONNX graph's input and output names

    def __init__(self, decode: dict | None = None, threshold: float = 0.5, refit: bool = True):
        self.decode = DecodeConfig(**dict(decode or {}))
        self.threshold = float(threshold)
        self.refit = bool(refit)
        self._split_net = None  # the held-out split's fitted net (the export when refit is false)

    def cross_validate(self, model: ModelSpec, dm, protocol) -> list[SplitOutputs]:
        def predict_split(est, grids) -> dict:
            self._split_net = est
            out = est.predict_outputs(grids)
            return {k: out[k].astype(np.float16) for k in ("quality", "rotation")}

        return run_protocol(model.make, dm.inputs, dm.targets, protocol, groups=dm.groups, predict_split=predict_split,
                            desc=f"{model.name} held-out scenes", state=model.protocol_state())

    def evaluate(self, folds: list[SplitOutputs], dm, out: Path, model_name: str) -> dict:
        from sklearn.metrics import accuracy_score, average_precision_score, precision_score, recall_score

        parts = [at_grasps({k: np.asarray(v, np.float32) for k, v in fo.outputs.items()}, dm.targets[fo.split.test])
                 for fo in folds]
        q = np.concatenate([p["quality"] for p in parts])
        y = np.concatenate([p["label"] for p in parts]).astype(int)
        ang = np.concatenate([p["angle_deg"] for p in parts])
        pred = (q >= self.threshold).astype(int)
        metrics = {"eval/scenes": int(sum(len(f.split.test) for f in folds)), "eval/grasps": int(len(y)),
                   "eval/positive_share": float(y.mean()) if len(y) else 0.0,
                   "eval/accuracy": float(accuracy_score(y, pred)) if len(y) else 0.0,
                   "eval/precision": float(precision_score(y, pred, zero_division=0)),
                   "eval/recall": float(recall_score(y, pred, zero_division=0)),
                   "eval/ap": float(average_precision_score(y, q)) if 0 < y.sum() < len(y) else 0.0,
                   "eval/rotation_error_deg_median": float(np.median(ang)) if len(ang) else 180.0,
                   "train/scenes": int(sum(len(f.split.train) for f in folds))}
        out.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(out / "heldout_grasps.npz", quality=q, label=y, angle_deg=ang)
        return metrics

    # ------------------------------------------------------------------ export (graspkit.training.fit_and_export)
    def final_data(self, dm, cfg: DictConfig):
        return dm.inputs, dm.targets

    def fitted_final(self):
        """The export's net without a refit (refit: false): the held-out split's, as VGN exports
        the net it validated. None (refit on every scene) after a resumed or re-exported run."""
        return None if self.refit else self._split_net

    def export_metadata(self, dm, cfg: DictConfig) -> dict:
        from dataclasses import asdict

        from perception.tsdf import ORIGIN, WORKSPACE

        return {"label_names": ["grasp"], "resolution": dm.resolution, "workspace_m": WORKSPACE,
                "origin_m": [float(v) for v in ORIGIN], "decode": asdict(self.decode),
                "data": {"name": dm.name, **dm.card()}}

    def print_report(self, metrics: dict, model_name: str, paper: dict, out: Path) -> None:
        table = results_table(f"6-DoF grasps: {model_name} ({metrics['eval/scenes']} held-out scenes, "
                              f"{metrics['eval/grasps']} executed grasps, {metrics['eval/positive_share']:.0%} successes)")
        for key, label in (("eval/accuracy", "quality accuracy"), ("eval/precision", "precision"),
                           ("eval/recall", "recall"), ("eval/ap", "average precision")):
            ref = paper.get(key)
            table.add_row(label, f"{metrics[key]:.3f}", "" if ref is None else f"{ref:.3f}")
        table.add_row("orientation error, successes (median)", f"{metrics['eval/rotation_error_deg_median']:.1f} deg", "")
        show(table, out, "heldout_grasps.npz; success rates: python simulate.py planner=EXPORT (experiment=sim_vgn)")
