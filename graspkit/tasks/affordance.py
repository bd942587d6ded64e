"""Purpose-based grasp maps on UMD-i: the paper's 4-round category-halves protocol, Table II
(purpose-detection error) and Table III (grasp-cell FP / FN rates) analogues, per-purpose F1
and the weighted F-measure of region maps, overlays, and export."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
from omegaconf import DictConfig
from tqdm.auto import tqdm

from datamodules.umd import AFFORDANCES, PURPOSES
from evaluation.affordance import cell_rates, f1_binary, purpose_errors, weighted_f_measure
from graspkit import export as ex
from graspkit.model_factory import ModelSpec, model_settings
from graspkit.report import results_table, show
from perception.texture_features import cell_labels

TASK = "affordance"
PAPER_TABLES = {"eval/purpose_error_mean": 13.83, "eval/grasp_fp_mean": 11.00, "eval/grasp_fn_mean": 10.47}


def model_outputs(est, kind: str) -> tuple[str, ...]:
    return tuple(est.module_.outputs if kind == "lightning" else est.outputs)


def predict_outputs(est, kind: str, images) -> dict:
    if kind == "lightning":
        return est.module_.predict_outputs(est.datamodule.encode(images))
    return est.predict_outputs(images)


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


@dataclass
class RoundOutputs:
    test: np.ndarray
    outputs: dict = field(default_factory=dict)


class AffordanceTask:
    name = TASK

    def __init__(self, grid_cols: int = 64, grid_rows: int = 48, threshold: float = 0.5, min_fraction: float = 0.5,
                 overlays: bool = True):
        self.cols, self.rows = int(grid_cols), int(grid_rows)
        self.threshold, self.min_fraction, self.overlays = float(threshold), float(min_fraction), overlays

    # ------------------------------------------------------------------ protocol
    def cross_validate(self, model: ModelSpec, dm, protocol) -> list[RoundOutputs]:
        rounds, state = [], model.protocol_state()
        with tqdm(list(protocol.splits(dm.categories_)), desc=f"{model.name} rounds", unit="round", leave=False,
                  disable=None) as bar:  # closed (cleared) before an error's one line
            for k, split in enumerate(bar):
                rounds.append(self._round(model, dm, state, k, split))
        return rounds

    def _round(self, model: ModelSpec, dm, state, k: int, split) -> RoundOutputs:
        saved = state.load(k, split.test) if state is not None else None
        if saved is not None:  # resume: this round finished before the run was stopped
            return RoundOutputs(split.test, {key[4:]: v for key, v in saved.items() if key.startswith("out_")})
        est = model.make(k)
        if state is not None and hasattr(est, "checkpoint_dir"):
            est.checkpoint_dir = state.checkpoint_dir(k)
        est.fit(dm.inputs[split.train], dm.targets[split.train])
        out = predict_outputs(est, model.kind, dm.inputs[split.test])
        if "grasp_maps" in out:
            out["grasp_grid"] = to_grid(out["grasp_maps"], self.cols, self.rows)
        if state is not None:
            state.save(k, test=split.test, **{f"out_{key}": v for key, v in out.items()})
        return RoundOutputs(split.test, out)

    # ------------------------------------------------------------------ metrics
    def evaluate(self, rounds: list[RoundOutputs], dm, out: Path, model_name: str) -> dict:
        metrics = {"eval/rounds": len(rounds), "eval/test_images_per_round": int(len(rounds[0].test))}
        cats = sorted(set(dm.categories_.tolist()))
        tables = []
        if "purposes" in rounds[0].outputs:
            err = np.full((len(cats), len(rounds)), np.nan)
            pooled_true, pooled_pred = [], []
            for r, ro in enumerate(rounds):
                true, pred = dm.labels[ro.test], ro.outputs["purposes"] >= 0.5
                pooled_true.append(true), pooled_pred.append(pred)
                e = purpose_errors(true, pred)
                for c, cat in enumerate(cats):
                    sel = dm.categories_[ro.test] == cat
                    if sel.any():
                        err[c, r] = 100.0 * e[sel].mean()
            per_round = np.nanmean(err, axis=0)
            metrics["eval/purpose_error_mean"], metrics["eval/purpose_error_std"] = float(per_round.mean()), float(per_round.std())
            t, p = np.concatenate(pooled_true), np.concatenate(pooled_pred)
            f1 = [f1_binary(t[:, j], p[:, j]) for j in range(len(PURPOSES))]
            for name, v in zip(PURPOSES, f1):
                metrics[f"eval/f1_{name}"] = v
            metrics["eval/purpose_f1_macro"] = float(np.mean(f1))
            tables.append(self._table_ii(cats, err, model_name))
        if "grasp_grid" in rounds[0].outputs:
            fp = np.full((len(cats), len(rounds)), np.nan)
            fn = np.full((len(cats), len(rounds)), np.nan)
            skipped = 0
            for r, ro in enumerate(rounds):
                per_cat = {c: ([], []) for c in cats}
                for i, idx in enumerate(ro.test):
                    for p, mask in dm.targets[idx]["grasp_maps"].items():
                        if mask is None:
                            skipped += 1
                            continue
                        truth = cell_labels(mask, self.cols, self.rows, self.min_fraction)
                        pred = normalise(ro.outputs["grasp_grid"][i, PURPOSES.index(p)]) >= self.threshold
                        a, b = cell_rates(truth, pred)
                        per_cat[dm.categories_[idx]][0].append(a), per_cat[dm.categories_[idx]][1].append(b)
                for c, cat in enumerate(cats):
                    if per_cat[cat][0]:
                        fp[c, r], fn[c, r] = 100 * np.nanmean(per_cat[cat][0]), 100 * np.nanmean(per_cat[cat][1])
            fp_round, fn_round = np.nanmean(fp, axis=0), np.nanmean(fn, axis=0)
            metrics["eval/grasp_fp_mean"], metrics["eval/grasp_fp_std"] = float(fp_round.mean()), float(fp_round.std())
            metrics["eval/grasp_fn_mean"], metrics["eval/grasp_fn_std"] = float(fn_round.mean()), float(fn_round.std())
            both = (fp_round + fn_round) / 2
            metrics["eval/grasp_fpfn_mean"], metrics["eval/grasp_fpfn_std"] = float(both.mean()), float(both.std())
            metrics["eval/grasp_maps_skipped"] = int(skipped)
            tables.append(self._table_iii(cats, fp, fn, model_name))
            if self.overlays:
                self._overlays(rounds[-1], dm, out / "overlays")
        if "regions" in rounds[0].outputs:
            scores = {a: [] for a in AFFORDANCES}
            for ro in rounds:
                for i, idx in enumerate(ro.test):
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

    @staticmethod
    def _table_ii(cats, err, model_name) -> str:
        header = ["category"] + [f"round {r + 1}" for r in range(err.shape[1])] + ["average"]
        lines = [f"**Table II analogue ({model_name}): purpose-detection error (%)** — paper average 13.83", "",
                 "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        for c, cat in enumerate(cats):
            lines.append("| " + " | ".join([cat] + [f"{v:.2f}" for v in err[c]] + [f"{np.nanmean(err[c]):.2f}"]) + " |")
        avg = np.nanmean(err, axis=0)
        lines.append("| " + " | ".join(["**average**"] + [f"{v:.2f}" for v in avg] + [f"{avg.mean():.2f}"]) + " |")
        return "\n".join(lines) + "\n"

    @staticmethod
    def _table_iii(cats, fp, fn, model_name) -> str:
        lines = [f"**Table III analogue ({model_name}): grasp-cell FP and FN rates (%)** — paper averages FP 11.00, FN 10.47", "",
                 "| category | FP rate | FN rate |", "|---|---|---|"]
        for c, cat in enumerate(cats):
            if np.isfinite(fp[c]).any():
                lines.append(f"| {cat} | {np.nanmean(fp[c]):.2f} | {np.nanmean(fn[c]):.2f} |")
            else:
                lines.append(f"| {cat} | — | — |")
        lines.append(f"| **average** | {np.nanmean(np.nanmean(fp, axis=0)):.2f} | {np.nanmean(np.nanmean(fn, axis=0)):.2f} |")
        lines.append("\n— : no grasp map for that category (UMD marks no grasp region on bowls).")
        return "\n".join(lines) + "\n"

    def _overlays(self, ro: RoundOutputs, dm, folder: Path) -> None:
        """Per test image and purpose: predicted grasp cells (red) vs. true grasp map (green)."""
        folder.mkdir(parents=True, exist_ok=True)
        for i, idx in enumerate(ro.test):
            rgb = dm.inputs[idx][..., :3].astype(np.uint8)
            for p, mask in dm.targets[idx]["grasp_maps"].items():
                if mask is None:
                    continue
                grid = normalise(ro.outputs["grasp_grid"][i, PURPOSES.index(p)])
                overlay_png(rgb, grid, mask, self.threshold, folder / f"{dm.names[idx]}_{p}.png")

    # ------------------------------------------------------------------ export
    def fit_and_export(self, model: ModelSpec, dm, folder: Path, cfg: DictConfig) -> Path:
        est = model.make(0)
        meta = {"task": TASK, "model": model.name, "label_names": list(PURPOSES), "affordances": list(AFFORDANCES),
                "grid": [self.cols, self.rows], "threshold": self.threshold, "settings": model_settings(cfg),
                "data": {"name": dm.name, "images": len(dm.inputs), "use_depth": bool(dm.use_depth)}}
        with ex.staged_dir(folder) as tmp:
            est.fit(dm.inputs, dm.targets) if model.kind == "estimator" else est.fit(dm.inputs, dm.targets, quiet=False)
            meta.update(ex.export_fitted(est, model.kind, tmp, dm.encode(dm.inputs[:2]), "images",
                                         ["purposes", "grasp_maps", "regions"]))
            meta["outputs"] = list(model_outputs(est, model.kind))
            if model.kind != "estimator":
                meta["image_size"], meta["in_channels"] = dm.image_size, dm.in_channels
            ex.write_meta(tmp, meta)
        return folder

    def print_report(self, metrics: dict, model_name: str, paper: dict, out: Path) -> None:
        table = results_table(f"purpose-based grasping on UMD-i: {model_name} ({metrics['eval/rounds']} rounds of category halves)", "metric (%)")
        for key in ("eval/purpose_error", "eval/grasp_fp", "eval/grasp_fn"):
            if f"{key}_mean" in metrics:
                table.add_row(key.split("/")[1], f"{metrics[f'{key}_mean']:.2f} ± {metrics[f'{key}_std']:.2f}",
                              f"{PAPER_TABLES[f'{key}_mean']:.2f}")
        if "eval/fwb_macro" in metrics:
            table.add_row("region F^w_beta (0-1)", f"{metrics['eval/fwb_macro']:.3f}", "")
        show(table, out, "tables.md has the per-category tables")


def overlay_png(rgb: np.ndarray, grid: np.ndarray, truth: np.ndarray | None, threshold: float, path: Path) -> Path:
    """The image with the predicted map as a heat overlay, predicted grasp cells outlined in
    red and (when given) the true grasp region outlined in green."""
    h, w = rgb.shape[:2]
    heat = cv2.resize(grid.astype(np.float32), (w, h), interpolation=cv2.INTER_NEAREST)
    colour = cv2.applyColorMap((heat * 255).astype(np.uint8), cv2.COLORMAP_JET)
    canvas = cv2.addWeighted(cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), 0.6, colour, 0.4, 0)
    pred, _ = cv2.findContours((heat >= threshold).astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    cv2.drawContours(canvas, pred, -1, (0, 0, 255), 1)
    if truth is not None:
        true, _ = cv2.findContours(truth.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        cv2.drawContours(canvas, true, -1, (0, 255, 0), 1)
    cv2.imwrite(str(path), canvas)
    return path
