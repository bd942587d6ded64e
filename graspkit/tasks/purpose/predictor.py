"""Purpose-map prediction from an export: detected purposes with scores, and per purpose the
grasp map and its best grasp point, on an RGB image of any size."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from datamodules.preprocessing import encode_rgbd
from datamodules.umd import PURPOSES
from evaluation.purpose import normalise, to_grid
from graspkit import export as ex
from graspkit.errors import GraspkitError
from perception.draw import overlay_png


class PurposePredictor:
    def __init__(self, export_dir: str | Path):
        self.folder = Path(export_dir)
        self.meta, self.session, self.estimator = ex.open_export(self.folder, "purpose")
        self.outputs = tuple(self.meta.get("outputs", ()))
        self.cols, self.rows = self.meta.get("grid", [64, 48])
        self.threshold = float(self.meta.get("threshold", 0.5))
        if self.session is not None:
            self.size = int(self.meta["image_size"])
            if int(self.meta.get("in_channels", 3)) != 3:
                raise GraspkitError("this export expects RGB + depth input; predict.py --image gives RGB only")

    def _run(self, rgb: np.ndarray) -> dict:
        if self.session is not None:
            x = encode_rgbd([rgb], self.size)
            purposes, grasp, regions = self.session.run(None, {"images": x})
            return {"purposes": purposes, "grasp_maps": grasp, "regions": regions}
        return self.estimator.predict_outputs([rgb])

    def affordance_map(self, rgb: np.ndarray, affordance: str = "grasp") -> np.ndarray:
        """The region map (probability per pixel) of one UMD affordance, at the image's size."""
        from datamodules.umd import AFFORDANCES

        if affordance not in AFFORDANCES:
            raise GraspkitError(f"unknown affordance '{affordance}' ({', '.join(AFFORDANCES)})")
        out = self._run(rgb)
        if "regions" not in out:
            raise GraspkitError(f"{self.folder}: this export predicts no region maps (model=heatmap_cnn does)")
        h, w = rgb.shape[:2]
        return cv2.resize(np.asarray(out["regions"][0, AFFORDANCES.index(affordance)], np.float32), (w, h),
                          interpolation=cv2.INTER_LINEAR)

    def raw_outputs(self, inputs) -> dict:
        """The model's raw outputs for dataset inputs (images): the contract test's parity check."""
        runs = [self._run(rgb) for rgb in inputs]
        return {k: np.concatenate([r[k] for r in runs]) for k in runs[0]}

    def predict(self, rgb: np.ndarray) -> dict:
        out = self._run(rgb)
        h, w = rgb.shape[:2]
        result = {"model": self.meta["model"]}
        if "purposes" in out:
            scores = out["purposes"][0]
            detected = [p for p, s in zip(PURPOSES, scores) if s >= 0.5] or [PURPOSES[int(np.argmax(scores))]]
            result["purpose_scores"] = {p: float(s) for p, s in zip(PURPOSES, scores)}
        else:
            detected = list(PURPOSES)  # this export has no purpose detector: maps for every purpose
            result["purpose_scores"] = None
        result["purposes"] = detected
        if "grasp_maps" in out:
            grids = normalise(to_grid(out["grasp_maps"][0], self.cols, self.rows))
            result["grasp"] = {}
            for p in detected:
                grid = grids[PURPOSES.index(p)]
                r, c = np.unravel_index(int(np.argmax(grid)), grid.shape)
                # the best cell's centre in the input image's pixels
                result["grasp"][p] = {"x": float((c + 0.5) * w / self.cols), "y": float((r + 0.5) * h / self.rows),
                                      "cells": int((grid >= self.threshold).sum()), "_grid": grid}
        result["_rgb"] = rgb
        return result

    # ------------------------------------------------------------------ the Predictor contract
    def predict_input(self, kind: str, value: str, options: dict | None = None) -> dict:
        if kind != "image":
            raise GraspkitError(f"a purpose-map export takes --image, not --{kind}")
        from perception.image_io import read_rgb

        return self.predict(read_rgb(value))

    def predict_batch(self, kind: str, values: list[str], options: dict | None = None) -> list[dict]:
        return [self.predict_input(kind, v, options) for v in values]

    @staticmethod
    def describe(result: dict) -> str:
        scores = result["purpose_scores"]
        lines = ["purposes: " + ", ".join(f"{p} ({scores[p]:.2f})" if scores else p for p in result["purposes"])]
        for p, g in (result.get("grasp") or {}).items():
            lines.append(f"  {p:<11} grasp at ({g['x']:.0f}, {g['y']:.0f}) px, {g['cells']} grasp cells")
        return "\n".join(lines)

    def save(self, result: dict, out: Path, stem: str) -> list[Path]:
        return write_maps(result["_rgb"], result, Path(out), stem, self.threshold)


def write_maps(rgb: np.ndarray, result: dict, out: Path, stem: str, threshold: float) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for p, g in (result.get("grasp") or {}).items():
        path = overlay_png(rgb, g["_grid"], None, threshold, out / f"{stem}_{p}_grasp.png")
        canvas = cv2.imread(str(path))
        cv2.drawMarker(canvas, (round(g["x"]), round(g["y"])), (255, 255, 255), cv2.MARKER_CROSS, 12, 2)
        cv2.imwrite(str(path), canvas)
        paths.append(path)
    return paths


Predictor = PurposePredictor
