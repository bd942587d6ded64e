"""3D core and models: renderer geometry, registration, plane removal, projection, models."""

import numpy as np
import open3d as o3d
import pytest
import torch

from perception.cloud_segmentation import SegmentationConfig, remove_table, table_plane
from perception.geometry import backproject
from perception.projection import ProjectionConfig, project
from perception.registration import RegistrationConfig, kabsch, merge_views, ransac_rigid, registration_errors
from perception.render import CaptureConfig, load_mesh, render_capture
from perception.errors import GraspkitError
from tests.helpers import ROOT

NOISELESS = dict(depth_noise_a=0.0, depth_noise_b=0.0, hole_fraction=0.0, edge_holes=0.0, max_yaw_deg=0.0, max_offset=0.0)


def _box_mesh(tmp_path, size=(0.1, 0.06, 0.04)):
    box = o3d.geometry.TriangleMesh.create_box(*size)  # corner at the origin
    box.translate(-np.array([size[0] / 2, size[1] / 2, 0]))
    path = tmp_path / "box.ply"
    o3d.io.write_triangle_mesh(str(path), box)
    return path, np.array(size)


def test_renderer_geometry_of_a_known_box(tmp_path):
    path, size = _box_mesh(tmp_path)
    cap = render_capture(load_mesh(path), CaptureConfig(n_views=2, **NOISELESS), seed=0)
    for depth, mask, T in zip(cap.depth, cap.object_mask, cap.T_world_camera):
        pts = backproject(depth, cap.K)
        world = pts @ T[:3, :3].T + T[:3, 3]
        obj = world[mask & np.isfinite(depth)]
        table = world[~mask & np.isfinite(depth)]
        assert len(obj) > 2000
        half = np.array([size[0] / 2, size[1] / 2])
        # every object pixel lies on the box (inside its bounds, on one of its faces)
        assert (np.abs(obj[:, :2]) <= half + 1e-4).all() and (obj[:, 2] >= -1e-4).all() and (obj[:, 2] <= size[2] + 1e-4).all()
        face = np.minimum.reduce([half[0] - np.abs(obj[:, 0]), half[1] - np.abs(obj[:, 1]), size[2] - obj[:, 2]])
        assert np.abs(face).max() < 1e-4
        assert np.abs(table[:, 2]).max() < 1e-4  # the table plane z = 0
    # the camera is at the configured distance from the object's centre
    centre = np.array([0, 0, size[2] / 2])
    assert np.isclose(np.linalg.norm(cap.T_world_camera[0][:3, 3] - centre), CaptureConfig().distance, atol=1e-6)


def test_kabsch_and_ransac_recover_a_known_transform():
    rng = np.random.default_rng(0)
    a = np.radians(25)
    T = np.eye(4)
    T[:3, :3] = [[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]]
    T[:3, 3] = [0.05, -0.02, 0.1]
    src = rng.uniform(-0.2, 0.2, (200, 3))
    dst = src @ T[:3, :3].T + T[:3, 3]
    assert np.allclose(kabsch(src, dst), T, atol=1e-9)
    dst_noisy = dst.copy()
    dst_noisy[:60] += rng.uniform(-0.1, 0.1, (60, 3))  # 30 % outliers
    est, inliers = ransac_rigid(src, dst_noisy, 0.005, 300, seed=1)
    assert np.allclose(est, T, atol=1e-6) and inliers[60:].all()


def test_registration_of_rendered_views_is_accurate():
    mesh = load_mesh(ROOT / "data" / "ycb_meshes" / "003_cracker_box.ply")
    cap = render_capture(mesh, CaptureConfig(n_views=3), seed=3)
    merged = merge_views(cap.intensity, cap.depth, cap.K, RegistrationConfig())
    rot, trans = registration_errors(merged.T_first_view, cap.T_world_camera)
    assert max(rot) < 3.0 and max(trans) < 5.0


def test_ransac_removes_the_table_under_an_object():
    rng = np.random.default_rng(0)
    table = np.column_stack([rng.uniform(-0.3, 0.3, 20000), rng.uniform(-0.3, 0.3, 20000), rng.normal(0, 0.001, 20000)])
    box = np.column_stack([rng.uniform(-0.03, 0.03, 3000), rng.uniform(-0.03, 0.03, 3000), rng.uniform(0.01, 0.1, 3000)])
    below = np.column_stack([rng.uniform(-0.3, 0.3, 500), rng.uniform(-0.3, 0.3, 500), rng.uniform(-0.2, -0.05, 500)])
    # seen from a camera above: put the camera at the origin, the table 0.6 m below it
    pts = np.concatenate([table, box, below]) - [0, 0, 0.6]
    cfg = SegmentationConfig()
    plane = table_plane(pts, cfg)
    assert np.allclose(np.abs(plane[:3]), [0, 0, 1], atol=1e-2)
    obj, _, clusters = remove_table(pts, cfg, plane)
    assert clusters == 1 and abs(len(obj) - 3000) < 50
    # seeded and deterministic (open3d's parallel RANSAC was not): the same plane to the bit
    for _ in range(3):
        np.testing.assert_array_equal(table_plane(pts, cfg), plane)
    assert plane[3] > 0  # normal toward the camera: heights above the table are positive
    with pytest.raises(GraspkitError, match="line"):
        table_plane(np.column_stack([np.linspace(0, 1, 50)] * 3), cfg)


def test_projection_normalises_size_and_position():
    rng = np.random.default_rng(0)
    cloud = np.column_stack([rng.uniform(-0.05, 0.05, 4000), rng.uniform(-0.02, 0.02, 4000), rng.uniform(0, 0.12, 4000)])
    cfg = ProjectionConfig(size=32)
    a = project(cloud, cfg)
    assert a.shape == (32, 32) and 0 <= a.min() and a.max() <= 1
    assert np.abs(project(cloud * 2.0, cfg) - a).max() < 1e-6  # size normalised away
    assert np.abs(project(cloud + [0.3, 0.1, 0.0], cfg) - a).max() < 1e-6  # position too
    kept = ProjectionConfig(size=32, keep_scale=True)
    assert (project(cloud * 2.0, kept) > 0).sum() > (project(cloud, kept) > 0).sum()  # the switch keeps scale


@pytest.fixture(scope="module")
def clouds():
    """Real-shaped partial clouds: two captures of four objects of different types."""
    from datamodules.shape3d import Shape3DDataModule

    dm = Shape3DDataModule(str(ROOT / "data" / "ycb_meshes"), str(ROOT / "data" / "ycb_meshes" / "grasp_types.csv"),
                           capture={"n_views": 2, "sweep_deg": 30}, objects=["003_cracker_box", "025_mug", "056_tennis_ball", "030_fork"],
                           cache_dir=str(ROOT / ".cache" / "shape3d_tests"), n_points=256)
    dm.setup()
    return dm


@pytest.mark.parametrize("classifier", ["euclid", "mlp", "svm"])
def test_eigenshape_fit_predict(clouds, classifier):
    from models.eigenshape import EigenshapeClassifier

    est = EigenshapeClassifier(n_components=4, classifier=classifier).fit(clouds.inputs, clouds.labels)
    proba = est.predict_proba(clouds.inputs)
    assert proba.shape == (8, len(est.classes_)) and np.allclose(proba.sum(1), 1)
    if classifier == "euclid":  # 1-NN recalls its own training samples
        assert (est.predict(clouds.inputs) == clouds.labels).all()


def test_pointnet_forward_backward_and_onnx(tmp_path, clouds):
    from graspkit.export import onnx_session, save_onnx
    from models.pointnet import PointNetModule

    torch.manual_seed(0)
    for tnet in (False, True):
        m = PointNetModule(num_classes=len(clouds.label_names), tnet=tnet)
        x = clouds.encode(clouds.inputs)
        assert x.shape == (8, 256, 3)
        logits = m(m.augment(x))
        assert logits.shape == (8, len(clouds.label_names)) and torch.isfinite(logits).all()
        torch.nn.functional.cross_entropy(logits, torch.as_tensor(clouds.labels)).backward()
        assert not [n for n, p in m.named_parameters() if p.grad is None]
        eager = m.inference_module()(x).detach().numpy()
        name = save_onnx(m.inference_module(), x[:2], tmp_path, "points", "probabilities",
                         {"points": {0: "batch"}, "probabilities": {0: "batch"}})
        onnx = onnx_session(tmp_path, name).run(None, {"points": x.numpy()})[0]
        assert np.abs(onnx - eager).max() < 1e-5


def test_texture_ignores_ray_cast_jitter():
    """Hit points on the table (z = 0) come back from the ray caster with float32 jitter whose
    sign depends on the CPU; the texture must not (it decides the SIFT matches of a capture)."""
    from perception.render import _value_noise

    rng = np.random.default_rng(0)
    table = np.column_stack([rng.uniform(-0.3, 0.3, 5000), rng.uniform(-0.3, 0.3, 5000), np.zeros(5000)])
    jitter = table + rng.choice([-6e-8, 0.0, 6e-8], size=table.shape)
    assert np.array_equal(_value_noise(jitter, 40.0, 1), _value_noise(table, 40.0, 1))
    floor = table - [0, 0, 0.75]  # another lattice plane (z * 40 = -30)
    assert np.array_equal(_value_noise(floor + (jitter - table), 40.0, 1), _value_noise(floor, 40.0, 1))
