"""Grasps labelled by physics (sim/labels.py) as a grasp2d dataset: each rendered scene is an
image, its successful grasps the positive rectangles and its failed ones the negative, so the
grasp2d task's nets, augmentation, protocol and rectangle metric run on it unchanged. The
images carry the sensor's depth (RGB + depth input). Folds group scenes by shard.

Make the labels first (`graspkit sim mode=labels labels.folder=FOLDER`); this module only reads them."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from datamodules.cornell import CornellDataModule, CornellImage
from perception.errors import GraspkitError
from perception.grasp2d import grasp_to_rect


class SimGraspDataModule(CornellDataModule):
    def __init__(self, root: str, max_images: int | None = None, use_depth: bool = True, min_positive: int = 1, **kw):
        super().__init__(root, None, max_images, use_depth, **kw)
        self.min_positive = int(min_positive)
        self.manifest = None

    def load(self) -> list[CornellImage]:
        root = Path(self.root)
        path = root / "manifest.json"
        if not path.is_file():
            raise GraspkitError(f"no grasp labels in {root} (no manifest.json): make them with `graspkit sim mode=labels labels.folder={root}`")
        try:
            self.manifest = json.loads(path.read_text())
        except ValueError as exc:
            raise GraspkitError(f"{path} is not valid JSON ({exc})") from None
        out = []
        for name in sorted(self.manifest.get("shards", {})):
            try:
                with np.load(root / name) as z:
                    shard = {k: z[k] for k in ("seeds", "rgb", "depth", "grasp_scene", "grasp_px", "grasp_success")}
            except (OSError, ValueError, KeyError) as exc:
                raise GraspkitError(f"{root / name}: not a grasp-label shard ({type(exc).__name__}: {exc})") from None
            for k, seed in enumerate(shard["seeds"]):
                mine = shard["grasp_scene"] == k
                rects = np.array([grasp_to_rect(*g) for g in shard["grasp_px"][mine]]).reshape(-1, 4, 2)
                ok = shard["grasp_success"][mine]
                if ok.sum() < self.min_positive:
                    continue
                out.append(CornellImage(f"scene{int(seed)}", name.removesuffix(".npz"), shard["rgb"][k], rects[ok],
                                        rects[~ok], shard["depth"][k] if self.want_depth else None))
                if self.max_images is not None and len(out) >= self.max_images:
                    return out
        if not out:
            raise GraspkitError(f"{root}: no scene with a successful grasp")
        return out

    def card(self) -> dict:
        """The model card's data entry: the label set's version, meshes and size."""
        m = self.manifest or {}
        shards = m.get("shards", {}).values()
        return {"sim_labels_version": m.get("version"), "meshes": m.get("meshes"), "scenes": sum(s["scenes"] for s in shards),
                "grasps": sum(s["grasps"] for s in shards), "successes": sum(s["successes"] for s in shards)}
