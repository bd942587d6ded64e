"""Planar grasps from a grasp2d export (ONNX Runtime, no torch): the top-k grasps of an RGB
image (with its depth image when the export was trained with depth), in the image's pixels,
and with a camera file each grasp's gripper pose in the robot frame (the scene task's
`robot_grasp`, at the depth under the grasp centre or the camera's table_depth)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from datamodules.preprocessing import depth_channel, encode_grasp_inputs
from graspkit import export as ex
from graspkit.errors import GraspkitError
from perception.draw import draw_grasps
from perception.grasp2d import decode_grasps, grasps_through, invert_affine
from perception.grasp_pose import CameraConfig, read_camera_file, robot_grasp
from perception.image_io import read_depth


def depth_at(depth: np.ndarray | None, x: float, y: float, camera: CameraConfig, radius: int = 3) -> float:
    """The median depth within `radius` px of (x, y), else the camera's table_depth."""
    if depth is not None:
        h, w = depth.shape
        r0, r1 = max(int(round(y)) - radius, 0), min(int(round(y)) + radius + 1, h)
        c0, c1 = max(int(round(x)) - radius, 0), min(int(round(x)) + radius + 1, w)
        patch = depth[r0:r1, c0:c1]
        if np.isfinite(patch).any():
            return float(np.nanmedian(patch))
    if camera.table_depth is not None:
        return camera.table_depth
    raise GraspkitError("no depth under the grasp: give --depth with readings there, or table_depth in the camera file")


class Grasp2DPredictor:
    def __init__(self, export_dir: str | Path):
        self.folder = Path(export_dir)
        self.meta, self.session, _ = ex.open_export(self.folder, "grasp2d")
        if self.session is None:
            raise GraspkitError(f"{self.folder}: a grasp2d export holds an ONNX net")
        self.image_height, self.crop = int(self.meta["image_height"]), int(self.meta["crop"])
        self.width_norm = float(self.meta["width_norm"])
        self.in_channels = int(self.meta.get("in_channels", 3))
        self.decode = dict(self.meta["decode"])

    def maps(self, image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(4, crop, crop) maps of one image (HxWx3 uint8, or HxWx4 with the depth channel) and
        the 2x3 map from the image into them."""
        x, frames = encode_grasp_inputs([image], self.image_height, self.crop)
        return self.session.run(None, {"images": x})[0][0], frames[0]

    def raw_outputs(self, inputs) -> dict:
        """The net's raw maps for dataset inputs (images, with depth as a 4th channel where
        trained so): the contract test's parity check."""
        return {"maps": np.stack([self.maps(image)[0] for image in inputs])}

    def predict(self, rgb: np.ndarray, depth: np.ndarray | None = None, camera: CameraConfig | None = None,
                top_k: int | None = None) -> dict:
        if self.in_channels == 4 and depth is None:
            raise GraspkitError("this export was trained on RGB-D: give --depth with the image")
        if self.in_channels == 3 and depth is not None and camera is None:
            raise GraspkitError("this export takes RGB only; --depth is used for robot poses, so give --camera too")
        image = np.dstack([rgb.astype(np.float32), depth_channel(depth)]) if self.in_channels == 4 else rgb
        maps, M = self.maps(image)
        decode = {**self.decode, "k": int(top_k or self.decode["k"])}
        grasps = grasps_through(decode_grasps(maps, width_norm=self.width_norm, **decode), invert_affine(M))
        out = []
        for g in grasps:
            entry = {"x": float(g[0]), "y": float(g[1]), "angle_deg": float(np.degrees(g[2])), "width_px": float(g[3]),
                     "jaw_px": float(g[4]), "quality": float(g[5])}
            if camera is not None:
                pose = {"x": g[0], "y": g[1], "theta_deg": float(np.degrees(g[2])), "width_px": float(g[3])}
                entry["robot_grasp"] = robot_grasp(pose, depth_at(depth, g[0], g[1], camera), camera)
            out.append(entry)
        return {"model": self.meta["model"], "grasps": out, "_rgb": rgb, "_grasps": grasps}

    # ------------------------------------------------------------------ the Predictor contract
    def predict_input(self, kind: str, value: str, options: dict | None = None) -> dict:
        if kind != "image":
            raise GraspkitError(f"a grasp2d export takes --image, not --{kind}")
        from perception.image_io import read_rgb

        options = options or {}
        rgb = read_rgb(value)
        depth = read_depth(options["depth"], rgb.shape[:2]) if options.get("depth") else None
        camera = CameraConfig.from_dict(read_camera_file(options["camera"])) if options.get("camera") else None
        return self.predict(rgb, depth, camera, options.get("top_k"))

    def predict_batch(self, kind: str, values: list[str], options: dict | None = None) -> list[dict]:
        return [self.predict_input(kind, v, options) for v in values]

    @staticmethod
    def describe(result: dict) -> str:
        lines = [f"{len(result['grasps'])} grasps ({result['model']}), best first:"]
        for i, g in enumerate(result["grasps"], 1):
            line = (f"  {i}. ({g['x']:.0f}, {g['y']:.0f}) px, angle {g['angle_deg']:.0f} deg, "
                    f"opening {g['width_px']:.0f} px, quality {g['quality']:.2f}")
            if "robot_grasp" in g:
                p = g["robot_grasp"]["position_m"]
                line += f"; robot frame ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m"
            lines.append(line)
            if "puma560" in g.get("robot_grasp", {}):
                from perception.puma560 import describe

                lines.append("     " + describe(g["robot_grasp"]["puma560"]))
        return "\n".join(lines)

    def save(self, result: dict, out: Path, stem: str) -> list[Path]:
        return [draw_grasps(result["_rgb"], result["_grasps"], None, Path(out) / f"{stem}_grasps.png")]


Predictor = Grasp2DPredictor
