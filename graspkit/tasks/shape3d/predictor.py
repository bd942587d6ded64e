"""3D grasp-type prediction from an export: a mesh (rendered capture + the whole pipeline), a
real single-view RGB-D capture (plane removal, object cloud), or a point cloud file."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from datamodules.preprocessing import encode_clouds
from graspkit import export as ex
from graspkit.errors import GraspkitError
from graspkit.results import probability_lines
from perception.cloud_segmentation import SegmentationConfig, remove_table, table_plane
from perception.draw import save_cloud_outputs
from perception.projection import ProjectionConfig, centred, project, table_frame
from perception.reconstruction import reconstruct
from perception.registration import RegistrationConfig, view_points
from perception.render import CaptureConfig, load_mesh


class Shape3DPredictor:
    def __init__(self, export_dir: str | Path):
        self.folder = Path(export_dir)
        self.meta, self.session, self.estimator = ex.open_export(self.folder, "shape3d")
        self.labels = list(self.meta["label_names"])
        self.segmentation = SegmentationConfig(**self.meta.get("segmentation", {}))
        self.clusters = None  # object-sized clusters left above the table (RGB-D input)

    # ------------------------------------------------------------------ inputs -> object cloud
    def cloud_from_mesh(self, path) -> np.ndarray:
        return reconstruct(load_mesh(path), CaptureConfig(**self.meta["capture"]),
                           RegistrationConfig(**self.meta["registration"]), self.segmentation, seed=0)["points"]

    def cloud_from_rgbd(self, capture: dict) -> np.ndarray:
        points = view_points(capture["depth"], capture["K"])
        if len(points) < 3:
            raise GraspkitError("the capture's depth has fewer than 3 valid readings")
        plane = table_plane(points, self.segmentation)
        obj, plane, self.clusters = remove_table(points, self.segmentation, plane)
        return centred(table_frame(obj, plane)).astype(np.float32)

    @staticmethod
    def cloud_from_file(path) -> np.ndarray:
        """A .ply/.pcd/.xyz object cloud already in a table frame (z up along the table normal,
        no table points), e.g. one written by `--out`; it is only shifted so its lowest point
        is at z = 0. Clouds with the table still in them are not segmented here."""
        import open3d as o3d

        path = Path(path)
        if not path.is_file():
            raise GraspkitError(f"point cloud not found: {path}")
        pts = np.asarray(o3d.io.read_point_cloud(str(path)).points)
        pts = pts[np.isfinite(pts).all(axis=1)] if len(pts) else pts
        if len(pts) < 10:
            raise GraspkitError(f"{path}: point cloud is empty or unreadable ({len(pts)} valid points)")
        return centred(pts).astype(np.float32)

    # ------------------------------------------------------------------ classification
    def raw_outputs(self, inputs) -> dict:
        """The model's raw outputs for dataset inputs (clouds): the contract test's parity check."""
        return {"probabilities": np.stack([[self.predict(c)["probabilities"][n] for n in self.labels] for c in inputs])}

    def predict(self, cloud: np.ndarray) -> dict:
        if self.session is not None:
            x = encode_clouds([cloud], int(self.meta["n_points"]), self.meta.get("point_scale"),
                              int(self.meta.get("sample_seed", 0)))
            p = self.session.run(None, {"points": x})[0][0]
        else:
            p = self.estimator.predict_proba([cloud])[0]
        best = int(np.argmax(p))
        out = {"grasp_type": self.labels[best], "probabilities": {n: float(v) for n, v in zip(self.labels, p)},
               "points": int(len(cloud))}
        if self.clusters is not None:
            out["clusters_above_table"] = self.clusters
        out["_cloud"] = cloud
        return out

    # ------------------------------------------------------------------ the Predictor contract
    def predict_input(self, kind: str, value: str, options: dict | None = None) -> dict:
        from perception.image_io import read_rgbd

        self.clusters = None
        if kind == "mesh":
            cloud = self.cloud_from_mesh(value)
        elif kind == "rgbd":
            cloud = self.cloud_from_rgbd(read_rgbd(value))
        elif kind == "points":
            cloud = self.cloud_from_file(value)
        else:
            raise GraspkitError(f"a shape3d export takes --mesh, --rgbd or --points, not --{kind}")
        return self.predict(cloud)

    def predict_batch(self, kind: str, values: list[str], options: dict | None = None) -> list[dict]:
        return [self.predict_input(kind, v, options) for v in values]

    @staticmethod
    def describe(result: dict) -> str:
        return "\n".join([f"grasp type: {result['grasp_type']}  ({result['points']} object points)",
                          *probability_lines(result["probabilities"])])

    @staticmethod
    def save(result: dict, out: Path, stem: str) -> list[Path]:
        cloud = result["_cloud"]
        return save_cloud_outputs(cloud, project(cloud, ProjectionConfig(size=64)), Path(out), stem)


Predictor = Shape3DPredictor
