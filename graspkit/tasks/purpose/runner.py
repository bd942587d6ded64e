"""Purpose-based grasp maps on UMD-i: the paper's 4-round category-halves protocol, Table II
(purpose-detection error) and Table III (grasp-cell FP / FN rates) analogues, per-purpose F1
and the weighted F-measure of region maps, overlays, and export."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
from omegaconf import DictConfig

from datamodules.umd import AFFORDANCES, PURPOSES
from evaluation.purpose import (balanced_threshold, f1_binary, map_average_precision, mean_rates, normalise,
                                purpose_errors, table_ii, table_iii, to_grid, weighted_f_measure)
from graspkit.model_factory import ModelSpec
from graspkit.protocol_runner import SplitOutputs, run_protocol
from graspkit.report import Column, job_metric, results_table, show
from perception.draw import overlay_png
from perception.texture_features import cell_labels

TASK = "purpose"
PAPER_TABLES = {"eval/purpose_error_mean": 13.83, "eval/grasp_fp_mean": 11.00, "eval/grasp_fn_mean": 10.47}


# The README's table (scripts/readme_results.py): rates in %, one row per model
README_COLUMNS = [Column("eval/purpose_error", "purpose error %", 1, 1),
                  Column("eval/grasp_fp", "grasp FP % at 0.5", 1, 1), Column("eval/grasp_fn", "grasp FN % at 0.5", 1, 1),
                  Column("eval/grasp_fp_tuned", "FP % at the balanced threshold", 1, 1),
                  Column("eval/grasp_fn_tuned", "FN % at the balanced threshold", 1, 1),
                  Column("eval/grasp_ap", "cell AP %", 1, 1)]


class PurposeTask:
    name = TASK

    def __init__(self, grid_cols: int = 64, grid_rows: int = 48, threshold: float = 0.5, min_fraction: float = 0.5,
                 overlays: bool = True):
        self.cols, self.rows = int(grid_cols), int(grid_rows)
        self.threshold, self.min_fraction, self.overlays = float(threshold), float(min_fraction), overlays

    # ------------------------------------------------------------------ protocol
    def cross_validate(self, model: ModelSpec, dm, protocol) -> list[SplitOutputs]:
        def predict_split(est, images) -> dict:
            out = est.predict_outputs(images)
            if "grasp_maps" in out:
                out["grasp_grid"] = to_grid(out["grasp_maps"], self.cols, self.rows)
            return out

        def predict_train(est, images) -> dict:  # for the threshold chosen on training images
            out = est.predict_outputs(images)
            return {"grasp_grid": to_grid(out["grasp_maps"], self.cols, self.rows)} if "grasp_maps" in out else {}

        return run_protocol(model.make, dm.inputs, dm.targets, protocol, groups=dm.categories_,
                            predict_split=predict_split, predict_train=predict_train,
                            desc=f"{model.name} rounds", state=model.protocol_state())

    # ------------------------------------------------------------------ metrics
    def evaluate(self, rounds: list[SplitOutputs], dm, out: Path, model_name: str) -> dict:
        metrics = {"eval/rounds": len(rounds), "eval/test_images_per_round": int(len(rounds[0].split.test))}
        cats = sorted(set(dm.categories_.tolist()))
        tables = []
        if "purposes" in rounds[0].outputs:
            err = np.full((len(cats), len(rounds)), np.nan)
            pooled_true, pooled_pred = [], []
            for r, ro in enumerate(rounds):
                true, pred = dm.labels[ro.split.test], ro.outputs["purposes"] >= 0.5
                pooled_true.append(true), pooled_pred.append(pred)
                e = purpose_errors(true, pred)
                for c, cat in enumerate(cats):
                    sel = dm.categories_[ro.split.test] == cat
                    if sel.any():
                        err[c, r] = 100.0 * e[sel].mean()
            per_round = np.nanmean(err, axis=0)
            metrics["eval/purpose_error_mean"], metrics["eval/purpose_error_std"] = float(per_round.mean()), float(per_round.std())
            t, p = np.concatenate(pooled_true), np.concatenate(pooled_pred)
            f1 = [f1_binary(t[:, j], p[:, j]) for j in range(len(PURPOSES))]
            for name, v in zip(PURPOSES, f1):
                metrics[f"eval/f1_{name}"] = v
            metrics["eval/purpose_f1_macro"] = float(np.mean(f1))
            tables.append(table_ii(cats, err, model_name))
        if "grasp_grid" in rounds[0].outputs:
            metrics.update(self._grasp_metrics(rounds, dm, cats, model_name, tables))
            if self.overlays:
                self._overlays(rounds[-1], dm, out / "overlays")
        if "regions" in rounds[0].outputs:
            scores = {a: [] for a in AFFORDANCES}
            for ro in rounds:
                for i, idx in enumerate(ro.split.test):
                    gt = dm.targets[idx]["regions"]
                    for j, a in enumerate(AFFORDANCES):
                        if gt[j].any():
                            pred = cv2.resize(ro.outputs["regions"][i, j], gt.shape[1:][::-1], interpolation=cv2.INTER_LINEAR)
                            scores[a].append(weighted_f_measure(pred, gt[j]))
            for a, v in scores.items():
                if v:
                    metrics[f"eval/fwb_{a}"] = float(np.mean(v))
            metrics["eval/fwb_macro"] = float(np.mean([np.mean(v) for v in scores.values() if v]))
        (out / "tables.md").write_text("\n".join(tables))
        return metrics

    def _maps(self, dm, indices, grids) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """(category, truth grid, normalised score grid) per (image, purpose with a grasp map)."""
        maps = []
        for i, idx in enumerate(indices):
            for p, mask in dm.targets[idx]["grasp_maps"].items():
                if mask is not None:
                    maps.append((dm.categories_[idx], cell_labels(mask, self.cols, self.rows, self.min_fraction),
                                 normalise(grids[i, PURPOSES.index(p)])))
        return maps

    def _grasp_metrics(self, rounds: list[SplitOutputs], dm, cats, model_name: str, tables: list) -> dict:
        """FP / FN rates at the fixed rule and at each round's balanced threshold (chosen on that
        round's training images), and cell-level average precision; per category, then round."""
        shape = (len(cats), len(rounds))
        rates = {rule: (np.full(shape, np.nan), np.full(shape, np.nan)) for rule in ("fixed", "tuned")}
        ap, thresholds = np.full(shape, np.nan), []
        tuned = all("train_grasp_grid" in ro.outputs for ro in rounds)
        for r, ro in enumerate(rounds):
            test = self._maps(dm, ro.split.test, ro.outputs["grasp_grid"])
            rule_t = {"fixed": self.threshold}
            if tuned:
                train = self._maps(dm, ro.split.train, ro.outputs["train_grasp_grid"])
                rule_t["tuned"] = balanced_threshold([t for _, t, _ in train], [g for _, _, g in train])
                thresholds.append(rule_t["tuned"])
            for c, cat in enumerate(cats):
                mine = [(t, g) for k, t, g in test if k == cat]
                if not mine:
                    continue
                truths, grids = [t for t, _ in mine], [g for _, g in mine]
                for rule, th in rule_t.items():
                    fp, fn = mean_rates(truths, grids, np.array([th]))
                    rates[rule][0][c, r], rates[rule][1][c, r] = 100 * fp[0], 100 * fn[0]
                ap[c, r] = 100 * np.nanmean([map_average_precision(t, g) for t, g in mine])
        metrics = {"eval/grasp_maps_skipped": int(sum(m is None for ro in rounds for idx in ro.split.test
                                                      for m in dm.targets[idx]["grasp_maps"].values()))}
        for rule, suffix in (("fixed", ""), ("tuned", "_tuned")):
            if rule == "tuned" and not tuned:
                continue
            fp_round, fn_round = (np.nanmean(a, axis=0) for a in rates[rule])
            both = (fp_round + fn_round) / 2
            for key, v in (("fp", fp_round), ("fn", fn_round), ("fpfn", both)):
                name = f"eval/grasp_{key}{suffix}"
                metrics[f"{name}_mean"], metrics[f"{name}_std"] = float(v.mean()), float(v.std())
            label = ("0.5 of each map's maximum" if rule == "fixed" else
                     "equal FP and FN rates on each round's training images")
            tables.append(table_iii(cats, *rates[rule], model_name, label))
        ap_round = np.nanmean(ap, axis=0)
        metrics["eval/grasp_ap_mean"], metrics["eval/grasp_ap_std"] = float(ap_round.mean()), float(ap_round.std())
        if thresholds:
            metrics["eval/grasp_threshold_mean"] = float(np.mean(thresholds))
        return metrics

    def _overlays(self, ro: SplitOutputs, dm, folder: Path) -> None:
        """Per test image and purpose: predicted grasp cells (red) vs. true grasp map (green)."""
        folder.mkdir(parents=True, exist_ok=True)
        for i, idx in enumerate(ro.split.test):
            rgb = dm.inputs[idx][..., :3].astype(np.uint8)
            for p, mask in dm.targets[idx]["grasp_maps"].items():
                if mask is None:
                    continue
                grid = normalise(ro.outputs["grasp_grid"][i, PURPOSES.index(p)])
                overlay_png(rgb, grid, mask, self.threshold, folder / f"{dm.names[idx]}_{p}.png")

    # ------------------------------------------------------------------ export (graspkit.training.fit_and_export)
    export_io = ("images", ["purposes", "grasp_maps", "regions"])  # the ONNX graph's input and output names

    def final_data(self, dm, cfg: DictConfig):
        return dm.inputs, dm.targets

    def export_metadata(self, dm, cfg: DictConfig) -> dict:
        return {"label_names": list(PURPOSES), "affordances": list(AFFORDANCES), "grid": [self.cols, self.rows],
                "threshold": self.threshold,
                "data": {"name": dm.name, "images": len(dm.inputs), "use_depth": bool(dm.use_depth)}}

    def fitted_metadata(self, est, dm, X, folder: Path) -> dict:
        meta = {"outputs": list(est.outputs)}
        if "grasp_maps" in est.outputs:
            # predict's grasp cells: the balanced threshold on the export's own training images
            maps = self._maps(dm, range(len(X)), to_grid(est.predict_outputs(X)["grasp_maps"], self.cols, self.rows))
            meta["threshold"] = balanced_threshold([t for _, t, _ in maps], [g for _, _, g in maps])
            meta["threshold_rule"] = "equal FP and FN rates on the training images"
        return meta

    def print_report(self, metrics: dict, model_name: str, paper: dict, out: Path) -> None:
        table = results_table(f"purpose-based grasping on UMD-i: {model_name} ({metrics['eval/rounds']} rounds of category halves)", "metric (%)")
        for key in ("eval/purpose_error", "eval/grasp_fp", "eval/grasp_fn"):
            if f"{key}_mean" in metrics:
                table.add_row(key.split("/")[1], f"{metrics[f'{key}_mean']:.2f} ± {metrics[f'{key}_std']:.2f}",
                              f"{PAPER_TABLES[f'{key}_mean']:.2f}")
        if "eval/fwb_macro" in metrics:
            table.add_row("region F^w_beta (0-1)", f"{metrics['eval/fwb_macro']:.3f}", "")
        show(table, out, "tables.md has the per-category tables")


def readme_comparisons(jobs: list[dict]) -> list[str]:
    """The README's lines under the paper table: each grasp-map model's FP / FN rates at the
    threshold chosen on training images (equal FP and FN there) and at 0.5 of the maximum, and
    its cell average precision."""
    lines = []
    for name in ("grasp_glm", "heatmap_cnn", "heatmap_cnn_scratch"):
        keys = ("fp_tuned", "fn_tuned", "threshold", "fp", "fn", "ap")
        v = [job_metric(jobs, name, f"eval/grasp_{k}_mean") for k in keys]
        if None not in v:
            lines.append(f"- {name}: FP/FN {v[0]:.2f}/{v[1]:.2f}% at the threshold balanced on training images "
                         f"(mean {v[2]:.2f}), {v[3]:.2f}/{v[4]:.2f}% at 0.5; AP {v[5]:.1f}%.")
    return lines
