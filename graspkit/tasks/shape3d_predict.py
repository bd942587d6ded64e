"""3D grasp-type prediction from an export: a mesh (rendered capture + the whole pipeline), a
real single-view RGB-D capture (plane removal, object cloud), or a point cloud file."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspkit import export as ex
from graspkit.errors import GraspkitError
from perception.cloud_segmentation import SegmentationConfig, remove_table, table_plane
from perception.projection import ProjectionConfig, centred, project, table_frame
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
        from datamodules.shape3d import reconstruct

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
    def predict(self, cloud: np.ndarray) -> dict:
        if self.session is not None:
            from datamodules.shape3d import sample_points

            x = sample_points(cloud, int(self.meta["n_points"]), np.random.default_rng(0), self.meta.get("point_scale"))
            p = self.session.run(None, {"points": x[None]})[0][0]
        else:
            p = self.estimator.predict_proba([cloud])[0]
        best = int(np.argmax(p))
        out = {"grasp_type": self.labels[best], "probabilities": {n: float(v) for n, v in zip(self.labels, p)},
               "points": int(len(cloud))}
        if self.clusters is not None:
            out["clusters_above_table"] = self.clusters
        return out


def save_cloud_outputs(cloud: np.ndarray, out: Path, stem: str) -> list[Path]:
    """The object cloud as PLY, and a picture: three orthographic views and the projected depth image."""
    import open3d as o3d

    out.mkdir(parents=True, exist_ok=True)
    ply = out / f"{stem}_object.ply"
    o3d.io.write_point_cloud(str(ply), o3d.geometry.PointCloud(o3d.utility.Vector3dVector(cloud.astype(np.float64))))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(12, 3))
    for ax, (i, j, name) in zip(axes, ((0, 1, "top (x-y)"), (0, 2, "front (x-z)"), (1, 2, "side (y-z)"))):
        ax.scatter(cloud[:, i], cloud[:, j], s=0.5, c=cloud[:, 2], cmap="viridis")
        ax.set_aspect("equal")
        ax.set_title(name)
    axes[3].imshow(project(cloud, ProjectionConfig(size=64)), cmap="gray")
    axes[3].set_title("projected depth")
    fig.tight_layout()
    png = out / f"{stem}_object.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return [ply, png]
