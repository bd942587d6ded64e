"""Scene prediction from an export: segment objects, classify each crop, measure region
properties and compute the grasp (and, with a camera, the gripper pose in the robot frame)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from graspkit import export as ex
from graspkit.errors import GraspkitError
from perception.grasp_pose import CameraConfig, object_depth, planar_grasp, robot_grasp
from perception.regionprops import region_props
from perception.segmentation import DepthSegmenter, EdgeSegmenter, crop


def make_segmenter(settings: dict, has_depth: bool):
    variant = settings.get("variant", "auto")
    if variant == "auto":
        variant = "depth" if has_depth else "edge"
    if variant == "edge":
        return EdgeSegmenter(**settings.get("edge", {}))
    if variant == "depth":
        return DepthSegmenter(**settings.get("depth", {}))
    raise GraspkitError(f"unknown segmentation variant '{variant}' (auto, edge or depth)")


class ScenePredictor:
    def __init__(self, export_dir: str | Path):
        self.folder = Path(export_dir)
        self.meta, self.session, self.estimator = ex.open_export(self.folder, "scene")
        self.labels = list(self.meta["label_names"])
        self.segmentation = self.meta.get("segmentation", {})
        if self.session is not None:
            self.size = int(self.meta["image_size"])
            self.keep_aspect = bool(self.meta.get("keep_aspect", False))  # exports before it had none

    def classify(self, crops: list[np.ndarray]) -> np.ndarray:
        if not crops:
            return np.zeros((0, len(self.labels)))
        if self.session is not None:
            from datamodules.scene import images_to_tensor

            x = images_to_tensor(crops, self.size, self.keep_aspect).numpy()
            return self.session.run(None, {"images": x})[0]
        return self.estimator.predict_proba(crops)

    def predict(self, rgb: np.ndarray, depth: np.ndarray | None = None, camera: CameraConfig | None = None) -> list[dict]:
        segmenter = make_segmenter(self.segmentation, depth is not None)
        seg = segmenter(rgb, depth, None if camera is None else camera.K)
        margin = float(self.segmentation.get("crop_margin", 0.1))
        probs = self.classify([crop(rgb, inst, margin) for inst in seg.instances])
        objects = []
        for k, (inst, p) in enumerate(zip(seg.instances, probs), start=1):
            props = region_props(inst.mask, label=k)
            best = int(np.argmax(p))
            entry = {
                "label": self.labels[best], "score": float(p[best]), "id": k,
                "area": props.area, "centroid": list(props.centroid), "orientation_deg": props.orientation_deg,
                "major_axis": props.major_axis, "minor_axis": props.minor_axis,
                "max_length": props.max_length, "min_length": props.min_length, "bbox": list(props.bbox),
                "grasp": planar_grasp(props),
            }
            if camera is not None:
                entry["robot_grasp"] = robot_grasp(entry["grasp"], object_depth(inst.mask, depth, camera), camera)
            entry["_mask"] = inst.mask
            objects.append(entry)
        return objects


def annotate(rgb: np.ndarray, objects: list[dict], path: Path) -> Path:
    """Contours, labels, centroid dots and major-axis lines (the paper's Figure 8)."""
    canvas = cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)
    thickness = max(1, round(max(rgb.shape[:2]) / 400))
    for obj in objects:
        contours, _ = cv2.findContours(obj["_mask"].astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        cv2.drawContours(canvas, contours, -1, (0, 255, 0), thickness)
        cx, cy = obj["centroid"]
        t = np.radians(obj["orientation_deg"])
        half = obj["major_axis"] / 2
        dx, dy = half * np.cos(t), -half * np.sin(t)  # screen y is up for the angle
        cv2.line(canvas, (round(cx - dx), round(cy - dy)), (round(cx + dx), round(cy + dy)), (255, 0, 0), thickness)
        cv2.circle(canvas, (round(cx), round(cy)), 2 + thickness, (0, 0, 255), -1)
        x, y = obj["bbox"][:2]
        cv2.putText(canvas, f"{obj['id']}: {obj['label']} {obj['score']:.2f}", (x, max(12, y - 4)),
                    cv2.FONT_HERSHEY_SIMPLEX, 0.4 * thickness, (0, 255, 255), thickness, cv2.LINE_AA)
    tmp = path.with_name(path.stem + ".partial.png")
    if not cv2.imwrite(str(tmp), canvas):
        raise GraspkitError(f"could not write {path}")
    tmp.replace(path)
    return path
