"""The tool part model's protocol (python train.py experiment=tool_parts): folds by tool over the
workshop tools' rendered views (datamodules/tool_parts.py), so every figure is on tools the fold's net
never saw. Figures per held-out point: accuracy and the intersection over union of each region (use,
handover, neither), pooled over the folds, and per tool. The export keeps every fold's net beside its
own (folds/<k>/, each with its held-out tools), so the physics benchmark plans each tool with the net that
never saw it (python simulate.py -m experiment=sim_tools planner=EXPORT)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from omegaconf import DictConfig

from graspkit.model_factory import ModelSpec
from graspkit.protocol_runner import SplitOutputs, run_protocol
from graspkit.report import results_table, show
from perception.tool_parts import REGIONS

TASK = "grasp6d"


def region_figures(y: np.ndarray, pred: np.ndarray, prefix: str = "eval/") -> dict:
    """Accuracy, IoU per region and their mean over the regions present."""
    out = {f"{prefix}accuracy": float((y == pred).mean()) if len(y) else 0.0}
    ious = []
    for k, r in enumerate(REGIONS):
        union = ((y == k) | (pred == k)).sum()
        if union:
            out[f"{prefix}iou_{r}"] = float(((y == k) & (pred == k)).sum() / union)
            ious.append(out[f"{prefix}iou_{r}"])
    out[f"{prefix}miou"] = float(np.mean(ious)) if ious else 0.0
    return out


class ToolPartsTask:
    name = TASK
    nets_only = True
    export_io = ("clouds", ("regions",))

    def __init__(self):
        self._folds: list = []  # (fitted net, held-out tools) per fold: exported beside the final net

    def cross_validate(self, model: ModelSpec, dm, protocol) -> list[SplitOutputs]:
        nets = []

        def predict_split(est, x) -> dict:
            nets.append(est)
            probs = est.predict_outputs(x)["regions"]
            return {"pred": np.concatenate([p[:len(c)].argmax(1) for p, c in zip(probs, x)]).astype(np.int8)}

        # no resume state: the fold nets live in memory until the export writes them
        folds = run_protocol(model.make, dm.inputs, dm.targets, protocol, groups=dm.groups, predict_split=predict_split,
                             desc=f"{model.name} folds by tool")
        self._folds = [(est, sorted(set(dm.groups[f.split.test].tolist()))) for est, f in zip(nets, folds)]
        return folds

    def evaluate(self, folds: list[SplitOutputs], dm, out: Path, model_name: str) -> dict:
        ys, preds, tools = [], [], []
        for f in folds:
            y = [dm.targets[i] for i in f.split.test]
            ys += y
            preds.append(f.outputs["pred"])
            tools += [np.full(len(t), dm.groups[i]) for t, i in zip(y, f.split.test)]
        y, pred, tool = np.concatenate(ys), np.concatenate(preds), np.concatenate(tools)
        metrics = {"eval/folds": len(folds), "eval/views": int(sum(len(f.split.test) for f in folds)),
                   "eval/points": int(len(y)), **region_figures(y, pred)}
        for name in sorted(set(tool.tolist())):
            sel = tool == name
            metrics.update(region_figures(y[sel], pred[sel], prefix=f"tool/{name}/"))
        out.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(out / "heldout_points.npz", label=y, pred=pred, tool=tool)
        return metrics

    def final_data(self, dm, cfg: DictConfig):
        return dm.inputs, dm.targets

    def export_metadata(self, dm, cfg: DictConfig) -> dict:
        return {"label_names": list(REGIONS), "data": {"name": dm.name, **dm.card()}}

    def fitted_metadata(self, est, dm, X, folder: Path) -> dict:
        """Each fold's net as an export of its own in folds/<k>/, with the tools it never saw."""
        from graspkit.export import write_meta

        entries = []
        for k, (net, held_out) in enumerate(self._folds):
            sub = Path(folder) / "folds" / str(k)
            sub.mkdir(parents=True, exist_ok=True)
            meta = {"task": TASK, "model": "tool_parts", "held_out": held_out,
                    **net.export(sub, X[:2], self.export_io[0], self.export_io[1])}
            meta.pop("checkpoint", None)
            write_meta(sub, meta)
            entries.append({"folder": f"folds/{k}", "held_out": held_out})
        return {"folds": entries}

    def print_report(self, metrics: dict, model_name: str, paper: dict, out: Path) -> None:
        table = results_table(f"Tool part model: {model_name} ({metrics['eval/folds']} folds by tool, "
                              f"{metrics['eval/views']} held-out views, {metrics['eval/points']} points)")
        for key, label in (("eval/accuracy", "point accuracy"), ("eval/miou", "mean IoU"),
                           *((f"eval/iou_{r}", f"IoU {r}") for r in REGIONS)):
            if key in metrics:
                table.add_row(label, f"{metrics[key]:.3f}", "")
        show(table, out, "heldout_points.npz; grasps: python simulate.py -m experiment=sim_tools planner=EXPORT")
