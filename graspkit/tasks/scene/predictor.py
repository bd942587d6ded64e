"""Scene prediction from an export: segment objects, classify each crop, measure region
properties and compute the grasp (and, with a camera, the gripper pose in the robot frame)."""

from __future__ import annotations

from pathlib import Path

import json

import numpy as np

from datamodules.preprocessing import encode_rgb
from graspkit import export as ex
from graspkit.errors import GraspkitError
from perception.draw import annotate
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
            x = encode_rgb(crops, self.size, self.keep_aspect)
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

    # ------------------------------------------------------------------ the Predictor contract
    def read_input(self, path, camera_file: str | None = None):
        """An RGB image, or an RGB-D capture .npz (rgb, depth, K: poses in the camera frame), and
        an optional camera JSON ({"K": 3x3, "T_base_camera": 4x4, "table_depth": metres})."""
        from perception.image_io import read_rgb, read_rgbd

        path = Path(path)
        depth, camera = None, None
        if path.suffix.lower() == ".npz":
            capture = read_rgbd(path)
            rgb, depth = capture["rgb"], capture["depth"]
            camera = {"K": capture["K"], "T_base_camera": np.eye(4)}
        else:
            rgb = read_rgb(path)
        if camera_file:
            camera = {**(camera or {}), **read_camera_file(camera_file)}
        return rgb, depth, (CameraConfig.from_dict(camera) if camera else None)

    def predict_input(self, kind: str, value: str, options: dict | None = None) -> list[dict]:
        if kind != "image":
            raise GraspkitError(f"a scene export takes --image, not --{kind}")
        rgb, depth, camera = self.read_input(value, (options or {}).get("camera"))
        return SceneObjects(self.predict(rgb, depth, camera), rgb)

    def predict_batch(self, kind: str, values: list[str], options: dict | None = None) -> list[list[dict]]:
        return [self.predict_input(kind, v, options) for v in values]

    @staticmethod
    def describe(objects: list[dict]) -> str:
        lines = [f"{len(objects)} object(s)"]
        for o in objects:
            g = o["grasp"]
            lines.append(f"  {o['id']}: {o['label']} ({o['score']:.2f})  area {o['area']}  centroid ({o['centroid'][0]:.1f}, "
                         f"{o['centroid'][1]:.1f})  orientation {o['orientation_deg']:.1f} deg  grasp theta "
                         f"{g['theta_deg']:.1f} deg, width {g['width_px']:.1f} px")
            if "robot_grasp" in o:
                pos = ", ".join(f"{v:.3f}" for v in o["robot_grasp"]["position_m"])
                lines.append(f"     gripper at ({pos}) m, opening {o['robot_grasp']['width_m'] * 1000:.0f} mm")
        return "\n".join(lines)

    @staticmethod
    def save(objects: list[dict], out: Path, stem: str) -> list[Path]:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        return [annotate(objects.rgb, objects, out / f"{stem}_objects.png")]


class SceneObjects(list):
    """The objects found in one image (a JSON list), with the image kept for drawing."""

    def __init__(self, objects, rgb: np.ndarray):
        super().__init__(objects)
        self.rgb = rgb


def read_camera_file(path) -> dict:
    cam_path = Path(path)
    try:
        loaded = json.loads(cam_path.read_text())
    except FileNotFoundError:
        raise GraspkitError(f"camera file not found: {cam_path}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise GraspkitError(f"camera file {cam_path} is not valid JSON ({exc})") from None
    if not isinstance(loaded, dict):
        raise GraspkitError(f"camera file {cam_path} must hold a JSON object")
    return loaded


Predictor = ScenePredictor
