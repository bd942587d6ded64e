"""From region properties to a gripper pose (paper Sec. II-D and the PUMA560 step).

Planar grasp (image): the gripper centre at the centroid, its jaws closing across the major
axis (theta = orientation + 90 deg, same convention as `orientation_deg`), opening = the
object's extent across the major axis (min_length) in pixels.

Robot frame: with intrinsics K and a depth for the object (the median of a depth image over
the mask, or a configured table-plane depth), the centroid and the two jaw contact points are
back-projected into the camera frame. The grasp frame has z = approach (along the viewing ray
towards the object), x = closing direction (orthogonalised against z), y = z cross x; the
camera-to-robot 4x4 transform T_base_camera maps it into the robot base frame.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from perception.errors import GraspkitError
from perception.geometry import check_transform, make_transform, pixel_ray
from perception.regionprops import RegionProps, _wrap_half_turn


@dataclass
class CameraConfig:
    K: np.ndarray
    T_base_camera: np.ndarray
    table_depth: float | None = None  # metres along the optical axis, used without a depth image
    workspace_box: np.ndarray | None = None  # 2x3 [[x0, y0, z0], [x1, y1, z1]] in the base frame (m)
    arm: str | None = None  # "puma560": each gripper pose gets the PUMA560's joints (base frame = T_base_camera's)

    @classmethod
    def from_dict(cls, d: dict) -> "CameraConfig":
        try:
            K = np.asarray(d["K"], dtype=np.float64)
        except (KeyError, TypeError, ValueError):
            raise GraspkitError("camera config needs 'K' (3x3 intrinsics)") from None
        if K.shape != (3, 3) or not np.isfinite(K).all() or K[0, 0] <= 0 or K[1, 1] <= 0:
            raise GraspkitError("camera K must be a finite 3x3 matrix with positive focal lengths")
        T = check_transform(d.get("T_base_camera", np.eye(4)), "camera T_base_camera")
        depth = d.get("table_depth")
        if depth is not None and not (np.isfinite(depth) and depth > 0):
            raise GraspkitError("camera table_depth must be a positive number of metres")
        box = d.get("workspace_box")
        if box is not None:
            try:
                box = np.asarray(box, dtype=np.float64)
            except (TypeError, ValueError):
                box = np.zeros(0)
            if box.shape != (2, 3) or not np.isfinite(box).all() or (box[0] > box[1]).any():
                raise GraspkitError("camera workspace_box must be [[x0, y0, z0], [x1, y1, z1]] (metres, base frame, "
                                    "x0 <= x1, y0 <= y1, z0 <= z1)")
        arm = d.get("arm")
        if arm is not None and arm != "puma560":
            raise GraspkitError(f"camera arm must be puma560 (or absent), not {arm!r}")
        return cls(K, T, None if depth is None else float(depth), box, arm)


def read_camera_file(path) -> dict:
    """A camera JSON file's object (K, T_base_camera, table_depth, ...), or a one-line error."""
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


def planar_grasp(props: RegionProps) -> dict:
    x, y = props.centroid
    return {"x": x, "y": y, "theta_deg": _wrap_half_turn(props.orientation_deg + 90.0), "width_px": props.min_length}


def object_depth(mask: np.ndarray, depth: np.ndarray | None, camera: CameraConfig) -> float:
    if depth is not None:
        values = depth[mask & np.isfinite(depth)]
        if values.size:
            return float(np.median(values))
    if camera.table_depth is not None:
        return camera.table_depth
    raise GraspkitError("no depth for the object: give a depth image with readings on it or camera table_depth")


def robot_grasp(grasp: dict, z: float, camera: CameraConfig) -> dict:
    """The gripper pose in the robot base frame: position (m), rotation matrix, quaternion
    (x, y, z, w), jaw opening (m), and the full 4x4 matrix."""
    K = camera.K
    t = np.radians(grasp["theta_deg"])
    d_img = np.array([np.cos(t), -np.sin(t)])  # closing direction in (x, row) pixel coordinates
    half = grasp["width_px"] / 2.0
    centre = z * pixel_ray(grasp["x"], grasp["y"], K)
    p_plus = z * pixel_ray(grasp["x"] + half * d_img[0], grasp["y"] + half * d_img[1], K)
    p_minus = z * pixel_ray(grasp["x"] - half * d_img[0], grasp["y"] - half * d_img[1], K)
    approach = centre / np.linalg.norm(centre)
    closing = p_plus - p_minus
    closing = closing - (closing @ approach) * approach
    if np.linalg.norm(closing) < 1e-12:
        raise GraspkitError("degenerate grasp: the closing direction is parallel to the viewing ray")
    closing /= np.linalg.norm(closing)
    R_cam = np.column_stack([closing, np.cross(approach, closing), approach])
    T_base_grasp = camera.T_base_camera @ make_transform(R_cam, centre)
    R = T_base_grasp[:3, :3]
    out = {
        "position_m": T_base_grasp[:3, 3].tolist(),
        "quaternion_xyzw": rotation_to_quaternion(R).tolist(),
        "rotation": R.tolist(),
        "width_m": float(np.linalg.norm(p_plus - p_minus)),
        "depth_m": float(z),
        "T_base_grasp": T_base_grasp.tolist(),
    }
    if camera.arm == "puma560":  # joint angles and a reachability flag (analytic IK, joint limits)
        from perception.puma560 import solve

        out["puma560"] = solve(T_base_grasp)
    return out


def rotation_to_quaternion(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (x, y, z, w) with w >= 0 (Shepperd's method)."""
    m = R
    tr = np.trace(m)
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = [0.0, 0.0, 0.0, (m[k, j] - m[j, k]) / s]
        q[i] = 0.25 * s
        q[j] = (m[j, i] + m[i, j]) / s
        q[k] = (m[k, i] + m[i, k]) / s
    q = np.asarray(q)
    q /= np.linalg.norm(q)
    return q if q[3] >= 0 else -q
