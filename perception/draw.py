"""Pictures of results: grasp-map overlays, annotated scenes, object clouds. Predictors and
task runners both draw with these (OpenCV; matplotlib only for the cloud views)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from perception.errors import GraspkitError


def overlay_png(rgb: np.ndarray, grid: np.ndarray, truth: np.ndarray | None, threshold: float, path: Path) -> Path:
    """The image with the predicted map as a heat overlay, predicted grasp cells outlined in
    red and (when given) the true grasp region outlined in green."""
    h, w = rgb.shape[:2]
    heat = cv2.resize(grid.astype(np.float32), (w, h), interpolation=cv2.INTER_NEAREST)
    colour = cv2.applyColorMap((heat * 255).astype(np.uint8), cv2.COLORMAP_JET)
    canvas = cv2.addWeighted(cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), 0.6, colour, 0.4, 0)
    pred, _ = cv2.findContours((heat >= threshold).astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    cv2.drawContours(canvas, pred, -1, (0, 0, 255), 1)
    if truth is not None:
        true, _ = cv2.findContours(truth.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        cv2.drawContours(canvas, true, -1, (0, 255, 0), 1)
    cv2.imwrite(str(path), canvas)
    return path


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
        grasp = obj.get("grasp") or {}
        if grasp.get("collision"):  # the grasp's closing line in red: a finger lands on a neighbour
            g = np.radians(grasp["theta_deg"])
            w = grasp["width_px"] / 2
            ex, ey = w * np.cos(g), -w * np.sin(g)
            gx, gy = grasp["x"], grasp["y"]
            cv2.line(canvas, (round(gx - ex), round(gy - ey)), (round(gx + ex), round(gy + ey)), (0, 0, 255), thickness + 1)
        text = f"{obj['id']}: {obj['label']} {obj['score']:.2f}" + (" collides" if grasp.get("collision") else "")
        cv2.putText(canvas, text, (x, max(12, y - 4)),
                    cv2.FONT_HERSHEY_SIMPLEX, 0.4 * thickness, (0, 255, 255), thickness, cv2.LINE_AA)
    tmp = path.with_name(path.stem + ".partial.png")
    if not cv2.imwrite(str(tmp), canvas):
        raise GraspkitError(f"could not write {path}")
    tmp.replace(path)
    return path


def save_cloud_outputs(cloud: np.ndarray, projected: np.ndarray, out: Path, stem: str) -> list[Path]:
    """The object cloud as PLY, and a picture: three orthographic views and its projected depth image."""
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
    axes[3].imshow(projected, cmap="gray")
    axes[3].set_title("projected depth")
    fig.tight_layout()
    png = out / f"{stem}_object.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return [ply, png]


def draw_grasps(rgb: np.ndarray, grasps: np.ndarray, truth: np.ndarray | None, path: Path,
                hits: list[bool] | None = None) -> Path:
    """Planar grasp rectangles on the image: ground truth in green (thin), predicted grasps
    best first (the top one thickest; blue, or with `hits` cyan for a match and red for a
    miss), the jaws drawn thicker than the opening sides."""
    from perception.grasp2d import grasp_to_rect

    canvas = cv2.cvtColor(np.ascontiguousarray(rgb[..., :3]).astype(np.uint8), cv2.COLOR_RGB2BGR)
    zoom = max(1, round(640 / max(rgb.shape[:2])))  # small images are drawn 2x, so the rectangles show
    canvas = cv2.resize(canvas, None, fx=zoom, fy=zoom, interpolation=cv2.INTER_LINEAR) if zoom > 1 else canvas
    t = max(1, round(max(canvas.shape[:2]) / 320))
    for rect in ([] if truth is None else np.asarray(truth).reshape(-1, 4, 2)):
        cv2.polylines(canvas, [np.round(rect * zoom).astype(np.int32)], True, (0, 200, 0), 1, cv2.LINE_AA)
    for i, g in reversed(list(enumerate(np.asarray(grasps).reshape(-1, 6)))):
        c = grasp_to_rect(*g[:5]) * zoom
        colour = (255, 128, 0) if hits is None else ((255, 255, 0) if hits[i] else (0, 0, 255))
        width = t + 1 if i == 0 else t
        pts = np.round(c).astype(np.int32)
        cv2.line(canvas, tuple(pts[0]), tuple(pts[1]), colour, max(1, width - 1), cv2.LINE_AA)
        cv2.line(canvas, tuple(pts[2]), tuple(pts[3]), colour, max(1, width - 1), cv2.LINE_AA)
        cv2.line(canvas, tuple(pts[1]), tuple(pts[2]), colour, width, cv2.LINE_AA)  # the jaws
        cv2.line(canvas, tuple(pts[3]), tuple(pts[0]), colour, width, cv2.LINE_AA)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), canvas)
    return Path(path)


def draw_grasps_6d(depth: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray, grasps: list[dict], path: Path,
                   candidates=None, scores=None) -> Path:
    """A depth view (near: warm, far: cool; no reading: black) with each 6-DoF grasp projected: its
    two fingers, the palm line between them and the approach 5 cm back (best: green, others: orange).
    With `candidates` (N, 3 world points) and their `scores` in [0, 1]: the depth in grey, each
    candidate a dot from red (0) to green (1) under the grasps."""
    import cv2

    d = np.asarray(depth, np.float32)
    ok = np.isfinite(d)
    lo, hi = (np.percentile(d[ok], [2, 98]) if ok.any() else (0.0, 1.0))
    norm = np.clip((hi - np.nan_to_num(d, nan=hi)) / max(hi - lo, 1e-6), 0, 1)
    grey = candidates is not None
    img = cv2.cvtColor((80 + 150 * norm).astype(np.uint8), cv2.COLOR_GRAY2BGR) if grey else \
        cv2.applyColorMap((255 * norm).astype(np.uint8), cv2.COLORMAP_TURBO)
    img[~ok] = 0
    T_cw = np.linalg.inv(np.asarray(T_world_camera, float))
    if grey:
        order = np.argsort(np.asarray(scores, float))  # the best drawn last, on top
        for i in order:
            q = T_cw[:3, :3] @ np.asarray(candidates[i], float) + T_cw[:3, 3]
            if q[2] <= 1e-6:
                continue
            uv = (np.asarray(K, float) @ q)[:2] / q[2]
            s = float(np.clip(scores[i], 0.0, 1.0))
            cv2.circle(img, (int(round(uv[0])), int(round(uv[1]))), 2, (40, int(220 * s), int(220 * (1 - s))), -1)

    def px(p):
        q = T_cw[:3, :3] @ p + T_cw[:3, 3]
        uv = (np.asarray(K, float) @ q)[:2] / max(q[2], 1e-6)
        return tuple(int(round(v)) for v in uv)

    for k, g in reversed(list(enumerate(grasps))):  # the best drawn last, on top
        from scipy.spatial.transform import Rotation

        w = g["world"]
        R, c = Rotation.from_quat(w["quaternion_xyzw"]).as_matrix(), np.asarray(w["position_m"], float)
        x, z = R[:, 0], R[:, 2]
        half = max(float(g["width_m"]), 0.02) / 2
        colour = (60, 220, 60) if k == 0 else (40, 150, 255)
        thick = 3 if k == 0 else 1
        for side in (-1, 1):
            cv2.line(img, px(c + side * half * x - 0.025 * z), px(c + side * half * x + 0.029 * z), colour, thick)
        cv2.line(img, px(c - half * x - 0.025 * z), px(c + half * x - 0.025 * z), colour, thick)
        cv2.line(img, px(c - 0.025 * z), px(c - 0.075 * z), colour, thick)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), img)
    return path
