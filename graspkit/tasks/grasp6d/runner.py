"""6-DoF grasps on held-out train scenes, for both kinds of grasp6d model:
- the volumetric grasp net (data=labels6d): VGN's validation figures (the quality's accuracy,
  precision and recall at the executed grasps' voxels, its average precision), the orientation
  error of the successes;
- the grasp scorer over sampled candidates (data=grasp_candidates, model=grasp_scorer): per
  executed grasp, accuracy / precision / recall / AP of the VGN-rule head, AP of the strict-rule
  head, the failure cause's accuracy, and a reliability plot (calibration) per head.
Then the export. Success rates come from the physics benchmark (python simulate.py planner=EXPORT
..., experiment=sim_vgn)."""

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


def is_scorer(dm) -> bool:
    return getattr(dm, "kind", None) == "scorer"


class Grasp6DTask:
    name = TASK
    nets_only = True  # volumetric nets and the candidate scorer (a 'module' config)

    def __init__(self, decode: dict | None = None, threshold: float = 0.5, refit: bool = True, scorer: dict | None = None):
        self.decode = DecodeConfig(**dict(decode or {}))
        self.threshold = float(threshold)
        self.refit = bool(refit)
        self.scorer = dict(scorer or {})  # the scorer export's planner settings (its model.json's `planner`)
        self._split_net = None  # the held-out split's fitted net (the export when refit is false)
        self._scorer = False

    @property
    def export_io(self) -> tuple:
        """The ONNX graph's input and output names."""
        if self._scorer:
            return "candidates", ("vgn", "strict", "cause")
        return "grids", ("quality", "rotation", "width")

    def cross_validate(self, model: ModelSpec, dm, protocol) -> list[SplitOutputs]:
        self._scorer = is_scorer(dm)
        if self._scorer:
            def predict_scores(est, x) -> dict:
                self._split_net = est
                return est.predict_outputs(x)

            return run_protocol(model.make, dm.inputs, dm.targets, protocol, groups=dm.groups,
                                predict_split=predict_scores, desc=f"{model.name} held-out scenes",
                                state=model.protocol_state())

        def predict_split(est, grids) -> dict:
            self._split_net = est
            out = est.predict_outputs(grids)
            return {k: out[k].astype(np.float16) for k in ("quality", "rotation")}

        return run_protocol(model.make, dm.inputs, dm.targets, protocol, groups=dm.groups, predict_split=predict_split,
                            desc=f"{model.name} held-out scenes", state=model.protocol_state())

    def evaluate(self, folds: list[SplitOutputs], dm, out: Path, model_name: str) -> dict:
        from sklearn.metrics import accuracy_score, average_precision_score, precision_score, recall_score

        if is_scorer(dm):
            return self.evaluate_scorer(folds, dm, out)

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

    def evaluate_scorer(self, folds: list[SplitOutputs], dm, out: Path) -> dict:
        from sklearn.metrics import accuracy_score, average_precision_score, brier_score_loss, precision_score, \
            recall_score

        y = np.concatenate([dm.targets[f.split.test] for f in folds]).astype(int)
        o = {k: np.concatenate([np.asarray(f.outputs[k], np.float64) for f in folds]) for k in ("vgn", "strict", "cause")}
        ap = lambda t, s: float(average_precision_score(t, s)) if 0 < t.sum() < len(t) else 0.0  # noqa: E731
        seen, known, has_cause = y[:, 0] >= 0, y[:, 1] >= 0, y[:, 2] >= 0
        vy, vo = y[seen, 0], o["vgn"][seen]
        pred = (vo >= self.threshold).astype(int)
        metrics = {"eval/scenes": int(sum(len(np.unique(dm.groups[f.split.test])) for f in folds)),
                   "eval/grasps": int(len(y)), "eval/positive_share": float(vy.mean()) if len(vy) else 0.0,
                   "eval/accuracy": float(accuracy_score(vy, pred)) if len(vy) else 0.0,
                   "eval/precision": float(precision_score(vy, pred, zero_division=0)),
                   "eval/recall": float(recall_score(vy, pred, zero_division=0)),
                   "eval/ap": ap(vy, vo),
                   "eval/brier": float(brier_score_loss(vy, vo)) if len(vy) else 0.0,
                   "eval/strict_grasps": int(known.sum()),
                   "eval/strict_positive_share": float(y[known, 1].mean()) if known.any() else 0.0,
                   "eval/strict_ap": ap(y[known, 1], o["strict"][known]),
                   "eval/strict_brier": float(brier_score_loss(y[known, 1], o["strict"][known])) if known.any() else 0.0,
                   "eval/cause_accuracy": float((o["cause"][has_cause].argmax(1) == y[has_cause, 2]).mean())
                   if has_cause.any() else 0.0,
                   "train/scenes": int(sum(len(np.unique(dm.groups[f.split.train])) for f in folds)),
                   "train/grasps": int(sum(len(f.split.train) for f in folds))}
        out.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(out / "heldout_candidates.npz", vgn=o["vgn"], strict=o["strict"], cause=o["cause"], label=y)
        reliability_plot({"VGN's rule": (vy, vo), "strict rule": (y[known, 1], o["strict"][known])},
                         out / "reliability.png")
        return metrics

    # ------------------------------------------------------------------ export (graspkit.training.fit_and_export)
    def final_data(self, dm, cfg: DictConfig):
        self._scorer = is_scorer(dm)
        return dm.inputs, dm.targets

    def fitted_final(self):
        """The export's net without a refit (refit: false): the held-out split's, as VGN exports
        the net it validated. None (refit on every scene) after a resumed or re-exported run."""
        return None if self.refit else self._split_net

    def export_metadata(self, dm, cfg: DictConfig) -> dict:
        from dataclasses import asdict

        from perception.tsdf import ORIGIN, WORKSPACE

        if is_scorer(dm):
            from sim.labels6d import SCORER_CAUSES

            return {"label_names": ["vgn", "strict"], "causes": list(SCORER_CAUSES), "planner": self.scorer,
                    "data": {"name": dm.name, **dm.card()}}
        return {"label_names": ["grasp"], "resolution": dm.resolution, "workspace_m": WORKSPACE,
                "origin_m": [float(v) for v in ORIGIN], "decode": asdict(self.decode),
                "data": {"name": dm.name, **dm.card()}}

    def print_report(self, metrics: dict, model_name: str, paper: dict, out: Path) -> None:
        if "eval/strict_ap" in metrics:
            table = results_table(f"6-DoF grasp scorer: {model_name} ({metrics['eval/scenes']} held-out scenes, "
                                  f"{metrics['eval/grasps']} executed grasps, {metrics['eval/positive_share']:.0%} "
                                  f"successes under VGN's rule)")
            for key, label in (("eval/accuracy", "VGN rule: accuracy"), ("eval/precision", "VGN rule: precision"),
                               ("eval/recall", "VGN rule: recall"), ("eval/ap", "VGN rule: average precision"),
                               ("eval/strict_ap", f"strict rule: average precision ({metrics['eval/strict_grasps']} grasps)"),
                               ("eval/cause_accuracy", "failure cause: accuracy")):
                table.add_row(label, f"{metrics[key]:.3f}", "")
            show(table, out, "heldout_candidates.npz, reliability.png; success rates: python simulate.py planner=EXPORT")
            return
        table = results_table(f"6-DoF grasps: {model_name} ({metrics['eval/scenes']} held-out scenes, "
                              f"{metrics['eval/grasps']} executed grasps, {metrics['eval/positive_share']:.0%} successes)")
        for key, label in (("eval/accuracy", "quality accuracy"), ("eval/precision", "precision"),
                           ("eval/recall", "recall"), ("eval/ap", "average precision")):
            ref = paper.get(key)
            table.add_row(label, f"{metrics[key]:.3f}", "" if ref is None else f"{ref:.3f}")
        table.add_row("orientation error, successes (median)", f"{metrics['eval/rotation_error_deg_median']:.1f} deg", "")
        show(table, out, "heldout_grasps.npz; success rates: python simulate.py planner=EXPORT (experiment=sim_vgn)")


def reliability_plot(heads: dict, path: Path, bins: int = 10) -> Path:
    """Observed success share against the predicted probability, per head, in `bins` equal bins."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    ax.plot([0, 1], [0, 1], color="0.6", lw=1, ls="--")
    edges = np.linspace(0, 1, bins + 1)
    for name, (y, p) in heads.items():
        if not len(y):
            continue
        k = np.clip(np.digitize(p, edges) - 1, 0, bins - 1)
        xs = [p[k == b].mean() for b in range(bins) if (k == b).any()]
        ys = [y[k == b].mean() for b in range(bins) if (k == b).any()]
        ax.plot(xs, ys, marker="o", label=f"{name} ({len(y)} grasps)")
    ax.set_xlabel("predicted success probability")
    ax.set_ylabel("observed success share")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
