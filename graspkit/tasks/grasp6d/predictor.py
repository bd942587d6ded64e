"""6-DoF grasps from a grasp6d export (ONNX Runtime, no torch): one depth view with its camera
-> the workspace TSDF -> the net's quality, orientation and opening volumes -> VGN's selection ->
ranked grasps, each a pose (world and camera frames), an opening and a score."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspkit import export as ex
from graspkit.errors import GraspkitError
from perception.grasp6d import DecodeConfig, decode, observation_grid


def read_view(path, camera_path=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(depth metres with NaN for no reading, K, T_world_camera) from a .npz view (depth, K,
    T_world_camera), or from a .npy / 16-bit .png depth image and a camera JSON file."""
    from perception.grasp_pose import read_camera_file
    from perception.image_io import read_depth, read_npz

    path = Path(path)
    if path.suffix.lower() == ".npz":
        arrays = read_npz(path, "depth view")
        missing = [k for k in ("depth", "K", "T_world_camera") if k not in arrays and not (k != "depth" and camera_path)]
        if missing:
            raise GraspkitError(f"{path}: a depth view needs depth, K and T_world_camera (or --camera); missing {', '.join(missing)}")
        depth = read_depth(arrays["depth"], None, str(path))
        cam = {"K": arrays.get("K"), "T_world_camera": arrays.get("T_world_camera")}
    else:
        if camera_path is None:
            raise GraspkitError(f"{path}: a depth image needs its camera (--camera camera.json with K and T_world_camera)")
        depth = read_depth(path)
        cam = {}
    if camera_path:
        cam.update(read_camera_file(camera_path))
    K, T = cam.get("K"), cam.get("T_world_camera")
    where = camera_path or path
    if K is None or T is None:
        raise GraspkitError(f"{where}: the camera needs K (3x3) and T_world_camera (4x4)")
    try:
        K, T = np.asarray(K, float), np.asarray(T, float)
    except (TypeError, ValueError):
        raise GraspkitError(f"{where}: K and T_world_camera must be numbers") from None
    if K.shape != (3, 3) or T.shape != (4, 4) or not (np.isfinite(K).all() and np.isfinite(T).all()):
        raise GraspkitError(f"{where}: K must be a finite 3x3 and T_world_camera a finite 4x4 matrix")
    if K[0, 0] <= 0 or K[1, 1] <= 0:
        raise GraspkitError(f"{where}: K's focal lengths must be positive")
    return depth, K, T


class Grasp6DPredictor:
    def __init__(self, export_dir: str | Path):
        self.folder = Path(export_dir)
        self.meta, self.session, _ = ex.open_export(self.folder, "grasp6d")
        self.resolution = int(self.meta["resolution"])
        self.decode_cfg = DecodeConfig(**self.meta.get("decode", {}))

    def volumes(self, grids) -> dict:
        x = np.stack([np.asarray(g, np.float32) for g in grids])[:, None]
        quality, rotation, width = self.session.run(None, {"grids": x})
        return {"quality": quality, "rotation": rotation, "width": width}

    def raw_outputs(self, inputs) -> dict:
        """The net's volumes for dataset inputs (grids): the contract test's parity check."""
        outs = [self.volumes([g]) for g in inputs]
        return {k: np.concatenate([o[k] for o in outs]) for k in ("quality", "rotation", "width")}

    def plan(self, depth, K, T_world_camera, top_k: int | None = None) -> dict:
        grid = observation_grid(depth, K, T_world_camera, self.resolution)
        if not (grid > 0).any():
            raise GraspkitError("the view shows nothing in the 0.30 m workspace (empty TSDF): check T_world_camera")
        v = self.volumes([grid])
        cfg = self.decode_cfg
        if top_k is not None:
            from dataclasses import replace

            cfg = replace(cfg, max_grasps=int(top_k))
        found = decode(grid, v["quality"][0, 0], v["rotation"][0], v["width"][0, 0], cfg)
        T_camera_world = np.linalg.inv(T_world_camera)
        grasps = []
        for g in found:
            Tw = np.eye(4)
            Tw[:3, :3], Tw[:3, 3] = g["rotation"], g["position"]
            Tc = T_camera_world @ Tw
            grasps.append({"score": round(g["score"], 4), "width_m": round(g["width"], 4), "voxel": g["voxel"],
                           "world": _pose(Tw), "camera": _pose(Tc)})
        return {"grasps": grasps, "best_quality": round(float(v["quality"].max()), 4),
                "_depth": depth, "_K": K, "_T": np.asarray(T_world_camera, float)}

    # ------------------------------------------------------------------ the Predictor contract
    def predict_input(self, kind: str, value: str, options: dict | None = None) -> dict:
        options = options or {}
        if kind != "depth":
            raise GraspkitError(f"a grasp6d export takes --depth, not --{kind}")
        depth, K, T = read_view(value, options.get("camera"))
        return self.plan(depth, K, T, options.get("top_k"))

    def predict_batch(self, kind: str, values: list[str], options: dict | None = None) -> list[dict]:
        return [self.predict_input(kind, v, options) for v in values]

    @staticmethod
    def describe(result: dict) -> str:
        if not result["grasps"]:
            return f"no grasp above the quality threshold (best quality {result['best_quality']:.3f})"
        lines = [f"{len(result['grasps'])} grasps, best first (world frame: position m, quaternion xyzw):"]
        for k, g in enumerate(result["grasps"]):
            p, q = g["world"]["position_m"], g["world"]["quaternion_xyzw"]
            lines.append(f"  {k + 1}. score {g['score']:.3f}  at ({p[0]:+.3f}, {p[1]:+.3f}, {p[2]:+.3f})  "
                         f"q ({q[0]:+.3f}, {q[1]:+.3f}, {q[2]:+.3f}, {q[3]:+.3f})  opening {g['width_m'] * 100:.1f} cm")
        return "\n".join(lines)

    @staticmethod
    def save(result: dict, out: Path, stem: str) -> list[Path]:
        """The depth view (colour-mapped) with each grasp's fingers and approach drawn, best in green."""
        from perception.draw import draw_grasps_6d

        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        return [draw_grasps_6d(result["_depth"], result["_K"], result["_T"], result["grasps"], out / f"{stem}_grasps.png")]


def _pose(T: np.ndarray) -> dict:
    from perception.grasp_pose import rotation_to_quaternion

    return {"position_m": [round(float(v), 5) for v in T[:3, 3]],
            "quaternion_xyzw": [round(float(v), 5) for v in rotation_to_quaternion(T[:3, :3])]}


Predictor = Grasp6DPredictor
