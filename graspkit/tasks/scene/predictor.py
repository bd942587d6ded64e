"""Scene prediction from an export: segment objects, classify each crop, measure region
properties and compute the grasp (and, with a camera, the gripper pose in the robot frame)."""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path

import numpy as np

from datamodules.preprocessing import encode_rgb
from graspkit import export as ex
from graspkit.errors import GraspkitError
from perception.draw import annotate
from perception.grasp_pose import CameraConfig, object_depth, planar_grasp, read_camera_file, robot_grasp
from perception.regionprops import region_props
from perception.segmentation import DepthSegmenter, EdgeSegmenter, crop
from perception.stages import Stages
from perception.table_rules import TableRules


TABLE_RULES = [f.name for f in fields(TableRules)]  # the depth section's settings the learned segmenter's objects go through


def make_segmenter(settings: dict, has_depth: bool, base: Path | None = None):
    """The segmenter `settings` (the task's `segmentation` section) name. A learned
    segmenter's relative `learned.path` is read against `base` (an export folder); roi and
    roi_mask settings of the depth section restrict the learned variant's objects too."""
    variant = settings.get("variant", "auto")
    if variant == "auto":
        variant = "depth" if has_depth else "edge"
    if variant == "edge":
        return EdgeSegmenter(**settings.get("edge", {}))
    if variant == "depth":
        return DepthSegmenter(**settings.get("depth", {}))
    if variant == "learned":
        from graspkit.tasks.scene.segmenter import load_segmenter, trained_segmenter

        learned = dict(settings.get("learned") or {})
        if learned.get("path") and base is not None and not Path(learned["path"]).is_absolute():
            learned["path"] = str(Path(base) / learned["path"])
        segmenter = load_segmenter(trained_segmenter(learned), learned.get("decode"))
        # the depth section's table workspace tests (learned.workspace) and roi restrict its objects too
        depth = settings.get("depth", {})
        rules = {k: depth[k] for k in [*TABLE_RULES, "fill_holes"] if k in depth}
        rules["workspace"] = bool(learned.get("workspace", True))
        if rules["workspace"] or rules.get("roi") is not None or rules.get("roi_mask") is not None:
            segmenter.region = DepthSegmenter(**rules).restrict
        return segmenter
    raise GraspkitError(f"unknown segmentation variant '{variant}' (auto, edge, depth or learned)")


class ScenePredictor:
    def __init__(self, export_dir: str | Path):
        self.folder = Path(export_dir)
        self.meta, self.session, self.estimator = ex.open_export(self.folder, "scene")
        self.labels = list(self.meta["label_names"])
        self.segmentation = self.meta.get("segmentation", {})
        self.reject = self.meta.get("reject") or None  # exports before open-set rejection have none
        self.gripper = {**GRIPPER, **(self.meta.get("gripper") or {})}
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

    def raw_outputs(self, inputs) -> dict:
        """The model's raw outputs for dataset inputs (crops): the contract test's parity check."""
        return {"probabilities": self.classify(list(inputs))}

    def predict(self, rgb: np.ndarray, depth: np.ndarray | None = None, camera: CameraConfig | None = None,
                workspace_mask: np.ndarray | None = None, timings: dict | None = None) -> list[dict]:
        """Every object found: label ('unknown' below the export's calibrated confidence),
        region properties, the planar grasp with its collision flag, and with a camera the
        gripper pose. The camera's workspace_box (base frame) and `workspace_mask` (HxW bool)
        keep only objects whose centre lies inside them (RGB-D only). `timings`, when given,
        receives ms per stage (the segmenter's own stages, then crops, classification, region
        properties, grasp and collision check)."""
        t = Stages()
        settings = self.segmentation
        if depth is not None and (workspace_mask is not None or (camera is not None and camera.workspace_box is not None)):
            extra = {"roi_mask": workspace_mask}
            if camera is not None and camera.workspace_box is not None:
                extra.update(roi=camera.workspace_box.tolist(), roi_frame=camera.T_base_camera.tolist())
            settings = {**settings, "depth": {**settings.get("depth", {}), **extra}}
        with t("segmentation"):
            segmenter = make_segmenter(settings, depth is not None, self.folder)
            seg = segmenter(rgb, depth, None if camera is None else camera.K)
        margin = float(self.segmentation.get("crop_margin", 0.1))
        with t("crops"):
            crops = [crop(rgb, inst, margin) for inst in seg.instances]
        with t("classification"):
            probs = self.classify(crops)  # every crop of the scene in one batched run
        objects = []
        labels = np.zeros(rgb.shape[:2], np.int32)
        for k, inst in enumerate(seg.instances, start=1):
            labels[inst.mask] = k
        for k, (inst, p) in enumerate(zip(seg.instances, probs), start=1):
            with t("region properties"):
                props = region_props(inst.mask, label=k)
            best = int(np.argmax(p))
            known = self.reject is None or float(p[best]) >= float(self.reject["threshold"])
            entry = {
                "label": self.labels[best] if known else "unknown", "score": float(p[best]), "id": k,
                "area": props.area, "centroid": list(props.centroid), "orientation_deg": props.orientation_deg,
                "major_axis": props.major_axis, "minor_axis": props.minor_axis,
                "max_length": props.max_length, "min_length": props.min_length, "bbox": list(props.bbox),
                "grasp": planar_grasp(props),
            }
            if not known:
                entry["closest_class"] = self.labels[best]
            with t("grasp and collision check"):
                hits = jaw_collisions(entry["grasp"], labels, k, **self.gripper)
                entry["grasp"]["collides_with"] = hits
                entry["grasp"]["collision"] = bool(hits)
                if camera is not None:
                    entry["robot_grasp"] = robot_grasp(entry["grasp"], object_depth(inst.mask, depth, camera), camera)
            entry["_mask"] = inst.mask
            objects.append(entry)
        if timings is not None:
            timings.update({f"segmentation: {k}": v for k, v in getattr(seg, "timings", {}).items()})
            timings.update(t.ms)
        return objects

    # ------------------------------------------------------------------ the Predictor contract
    def read_input(self, path, camera_file: str | None = None):
        """An RGB image, or an RGB-D capture .npz (rgb, depth, K: poses in the camera frame), and
        an optional camera JSON ({"K": 3x3, "T_base_camera": 4x4, "table_depth": metres})."""
        from perception.image_io import read_rgb, read_rgbd

        path = Path(path)
        depth, camera, mask = None, None, None
        if path.suffix.lower() == ".npz":
            capture = read_rgbd(path)
            rgb, depth = capture["rgb"], capture["depth"]
            camera = {"K": capture["K"], "T_base_camera": np.eye(4)}
        else:
            rgb = read_rgb(path)
        if camera_file:
            loaded = read_camera_file(camera_file)
            if loaded.get("workspace_mask") is not None:
                mask = read_workspace_mask(Path(camera_file).parent / str(loaded.pop("workspace_mask")), rgb.shape[:2])
            camera = {**(camera or {}), **loaded}
        return rgb, depth, (CameraConfig.from_dict(camera) if camera else None), mask

    def predict_input(self, kind: str, value: str, options: dict | None = None) -> list[dict]:
        if kind != "image":
            raise GraspkitError(f"a scene export takes --image, not --{kind}")
        rgb, depth, camera, mask = self.read_input(value, (options or {}).get("camera"))
        return SceneObjects(self.predict(rgb, depth, camera, mask), rgb)

    def predict_batch(self, kind: str, values: list[str], options: dict | None = None) -> list[list[dict]]:
        return [self.predict_input(kind, v, options) for v in values]

    @staticmethod
    def describe(objects: list[dict]) -> str:
        lines = [f"{len(objects)} object(s)"]
        for o in objects:
            g = o["grasp"]
            label = o["label"] if "closest_class" not in o else f"unknown, closest {o['closest_class']}"
            collision = f"  COLLIDES with {', '.join(map(str, g['collides_with']))}" if g.get("collision") else ""
            lines.append(f"  {o['id']}: {label} ({o['score']:.2f})  area {o['area']}  centroid ({o['centroid'][0]:.1f}, "
                         f"{o['centroid'][1]:.1f})  orientation {o['orientation_deg']:.1f} deg  grasp theta "
                         f"{g['theta_deg']:.1f} deg, width {g['width_px']:.1f} px{collision}")
            if "robot_grasp" in o:
                pos = ", ".join(f"{v:.3f}" for v in o["robot_grasp"]["position_m"])
                lines.append(f"     gripper at ({pos}) m, opening {o['robot_grasp']['width_m'] * 1000:.0f} mm")
                if "puma560" in o["robot_grasp"]:
                    from perception.puma560 import describe

                    lines.append("     " + describe(o["robot_grasp"]["puma560"]))
        return "\n".join(lines)

    @staticmethod
    def save(objects: list[dict], out: Path, stem: str) -> list[Path]:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        return [annotate(objects.rgb, objects, out / f"{stem}_objects.png")]


GRIPPER = {"finger_px": 10, "jaw_px": 16, "clearance_px": 6}


def jaw_regions(grasp: dict, shape, finger_px: float, jaw_px: float, clearance_px: float) -> np.ndarray:
    """The two fingers of a parallel gripper open around a planar grasp: rectangles `finger_px`
    thick along the closing direction (theta), `jaw_px` wide across it, their inner faces
    width/2 + clearance from the grasp centre. A bool image."""
    import cv2

    t = np.radians(grasp["theta_deg"])
    close = np.array([np.cos(t), -np.sin(t)])  # closing direction in (x, row) pixels, as robot_grasp
    across = np.array([-close[1], close[0]])
    centre = np.array([grasp["x"], grasp["y"]])
    inner = grasp["width_px"] / 2 + clearance_px
    out = np.zeros(shape, np.uint8)
    for side in (-1, 1):
        c = centre + side * (inner + finger_px / 2) * close
        corners = [c + a * finger_px / 2 * close + b * jaw_px / 2 * across for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
        cv2.fillPoly(out, [np.round(np.array(corners)).astype(np.int32)], 1)
    return out.astype(bool)


def jaw_collisions(grasp: dict, labels: np.ndarray, own: int, finger_px: float, jaw_px: float,
                   clearance_px: float) -> list[int]:
    """The ids of the other objects the open fingers would land on (sorted)."""
    fingers = jaw_regions(grasp, labels.shape, finger_px, jaw_px, clearance_px)
    hit = labels[fingers]
    return sorted(int(k) for k in np.unique(hit) if k not in (0, own))


class SceneObjects(list):
    """The objects found in one image (a JSON list), with the image kept for drawing."""

    def __init__(self, objects, rgb: np.ndarray):
        super().__init__(objects)
        self.rgb = rgb


def read_workspace_mask(path: Path, shape) -> np.ndarray:
    """A camera JSON's workspace_mask: a PNG beside it, nonzero = workspace, the image's size."""
    from perception.image_io import read_mask

    return read_mask(path, shape, "workspace mask")


Predictor = ScenePredictor
