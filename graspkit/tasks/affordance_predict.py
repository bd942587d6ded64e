"""Purpose-map prediction from an export: detected purposes with scores, and per purpose the
grasp map and its best grasp point, on an RGB image of any size."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from datamodules.umd import PURPOSES
from graspkit import export as ex
from graspkit.errors import GraspkitError
from graspkit.tasks.affordance import normalise, overlay_png, to_grid


class AffordancePredictor:
    def __init__(self, export_dir: str | Path):
        self.folder = Path(export_dir)
        self.meta, self.session, self.estimator = ex.open_export(self.folder, "affordance")
        self.outputs = tuple(self.meta.get("outputs", ()))
        self.cols, self.rows = self.meta.get("grid", [64, 48])
        self.threshold = float(self.meta.get("threshold", 0.5))
        if self.session is not None:
            self.size = int(self.meta["image_size"])
            if int(self.meta.get("in_channels", 3)) != 3:
                raise GraspkitError("this export expects RGB + depth input; predict.py --image gives RGB only")

    def _run(self, rgb: np.ndarray) -> dict:
        if self.session is not None:
            from datamodules.affordance import encode_images

            x = encode_images([rgb], self.size).numpy()
            purposes, grasp, regions = self.session.run(None, {"images": x})
            return {"purposes": purposes, "grasp_maps": grasp, "regions": regions}
        return self.estimator.predict_outputs([rgb])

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
        return result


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
