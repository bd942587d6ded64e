"""A mesh's capture turned into the object cloud the 3D grasp-type models read: the cognitive
grasp paper's pipeline (render the views, foreground per view, register and merge, remove the
table, align to the table frame). Training (datamodules/shape3d.py) and predict --mesh both
call `reconstruct`."""

from __future__ import annotations

import numpy as np

from perception.cloud_segmentation import SegmentationConfig, foreground_mask, remove_table, table_plane
from perception.projection import centred, table_frame
from perception.registration import RegistrationConfig, merge_views, registration_errors, view_points
from perception.render import CaptureConfig, render_capture


def reconstruct(mesh, capture: CaptureConfig, registration: RegistrationConfig, segmentation: SegmentationConfig,
                seed: int) -> dict:
    """One capture end to end: render, bi-layer foreground per view, sequential merging,
    plane reduction, alignment. Returns the object cloud (table frame) and diagnostics."""
    cap = render_capture(mesh, capture, seed)
    depths = [np.where(foreground_mask(d, segmentation), d, np.nan) for d in cap.depth]
    merged = merge_views(cap.intensity, depths, cap.K, registration)
    rot, trans = registration_errors(merged.T_first_view, cap.T_world_camera)
    # the table plane from the first view's full depth (the merged frame is that camera's)
    plane = table_plane(view_points(cap.depth[0], cap.K), segmentation)
    obj, plane, clusters = remove_table(merged.points, segmentation, plane)
    return {"points": centred(table_frame(obj, plane)).astype(np.float32), "rot_err_deg": np.array(rot),
            "trans_err_mm": np.array(trans), "clusters": clusters}
