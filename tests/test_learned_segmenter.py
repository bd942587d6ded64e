"""The learned class-agnostic segmenter's ends (perception/instance_seg.py), its net
(models/instance_seg.py) and the clutter benchmark's failure counts (evaluation/instances.py)."""

import numpy as np
import pytest
import torch

from perception.errors import GraspkitError
from tests.helpers import ROOT

MUG = ROOT / "data" / "rgbd_tabletop" / "red_mug.npz"


def _two_boxes(h=96, w=128):
    labels = np.zeros((h, w), np.int32)
    labels[10:30, 20:60] = 1  # 20 x 40 px
    labels[50:90, 80:100] = 2
    return labels


def test_targets_hold_each_objects_centre_and_offsets():
    from perception.instance_seg import OFFSET_SCALE, targets

    t = targets(_two_boxes(), stride=2)
    assert t.shape == (4, 48, 64)
    assert t[0].sum() == 10 * 20 + 20 * 10
    # object 1 at half resolution: rows 5..14, columns 10..29, centroid (9.5, 19.5)
    assert t[1, 9:11, 19:21].max() == pytest.approx(np.exp(-0.5 ** 2 * 2 / (2 * 16)), rel=1e-5)
    assert t[2, 5, 10] * OFFSET_SCALE == pytest.approx(19.5 - 10) and t[3, 5, 10] * OFFSET_SCALE == pytest.approx(9.5 - 5)
    assert (t[2:, t[0] == 0] == 0).all()


def test_decode_of_perfect_maps_gives_the_objects_back():
    """Panoptic-DeepLab's grouping: heatmap peaks are centres, every foreground pixel joins
    the centre its offset points to, at full resolution."""
    from perception.instance_seg import Decode, decode, targets

    labels = _two_boxes()
    t = targets(labels, stride=2)
    maps = np.stack([np.where(t[0] > 0, 8.0, -8.0), t[1], t[2], t[3]]).astype(np.float32)
    found = decode(maps, labels.shape, 2, Decode(min_area=10))
    for k in (1, 2):
        ids, counts = np.unique(found[labels == k], return_counts=True)
        assert counts.max() / counts.sum() > 0.97 and ids[np.argmax(counts)] > 0
    assert len(np.unique(found[found > 0])) == 2
    assert (found[labels == 0] == 0).mean() > 0.99


def test_encode_checks_its_input():
    from perception.image_io import read_rgbd
    from perception.instance_seg import encode

    c = read_rgbd(MUG)
    x = encode(c["rgb"], c["depth"], c["K"], "rgbd", 2)
    assert x.shape == (6, c["depth"].shape[0] // 2, c["depth"].shape[1] // 2) and np.isfinite(x).all()
    assert encode(None, c["depth"], c["K"], "depth", 2).shape[0] == 3
    with pytest.raises(GraspkitError, match="all NaN"):
        encode(c["rgb"], np.full_like(c["depth"], np.nan), c["K"])
    with pytest.raises(GraspkitError, match="inputs must be one of"):
        encode(c["rgb"], c["depth"], c["K"], "rgb")
    with pytest.raises(GraspkitError, match="needs a depth image"):
        encode(c["rgb"], None, None)


def test_instance_net_forward_backward_any_padded_size():
    from models.instance_seg import InstanceSegModule
    from perception.instance_seg import pad_to, targets

    module = InstanceSegModule(in_channels=6, base=4)
    x = torch.from_numpy(pad_to(np.random.default_rng(0).normal(size=(2, 6, 90, 120)).astype(np.float32)))
    y = torch.from_numpy(np.stack([pad_to(targets(_two_boxes(180, 240)))] * 2))
    assert x.shape[-2:] == (96, 128) and y.shape == (2, 4, 96, 128)
    parts = module.losses(module(x), y)
    parts["loss"].backward()
    assert all(torch.isfinite(v) for v in parts.values())
    assert all(p.grad is not None for p in module.parameters() if p.requires_grad)


def test_failure_counts_on_a_built_scene():
    from evaluation.instances import failures
    from perception.clutter import SURFACES

    labels = _two_boxes()
    surface = np.full(labels.shape, SURFACES["table"], np.uint8)
    surface[labels > 0] = SURFACES["object"]
    surface[0:8, :] = SURFACES["robot"]
    surface[:, 120:] = SURFACES["structure"]
    robot = np.zeros(labels.shape, bool)
    robot[0:8, 0:30] = True
    shelf = np.zeros(labels.shape, bool)
    shelf[40:60, 121:] = True
    half_a, half_b = labels == 1, labels == 1
    half_a = half_a & (np.arange(128)[None] < 40)
    half_b = half_b & ~half_a
    merged = (labels == 2) | np.pad(np.ones((5, 5), bool), ((10, 81), (55, 68)))
    counts = failures([robot, shelf, half_a, half_b, merged], labels, surface, heights=[0.05, 0.01])
    assert counts == {"robot_kept": 1, "off_table_kept": 1, "splits": 1, "merges": 0, "missed_flat": 0}
    both = labels > 0
    both[30:50, 20:100] = True  # and the table between them
    counts = failures([both], labels, surface, heights=[0.05, 0.01])
    assert counts["merges"] == 1 and counts["missed_flat"] == 1 and counts["splits"] == 0


def test_renders_know_what_each_pixel_shows():
    """The failure counts need the render's surfaces: robot arms over the table and what stands
    beyond it are marked, and the calibrated render's labels stay the objects'."""
    from perception.clutter import SURFACES, ClutterConfig, RandomizeConfig, load_meshes, render_clutter

    meshes = load_meshes(sorted((ROOT / "data" / "ycb_meshes").glob("0[0-1]*.ply"))[:4])
    for kind, surface in (("kuka", "robot"), ("shelf", "structure")):
        scene = render_clutter(meshes, ClutterConfig(randomize=RandomizeConfig(distractors=(kind,))), seed=0)
        assert ((scene.surface == SURFACES["object"]) == (scene.labels > 0)).all()
        assert (scene.surface == SURFACES[surface]).sum() > 1000
        assert len(scene.heights) == len(scene.objects) and all(h > 0 for h in scene.heights)


def test_learned_variant_errors_are_one_line(tmp_path):
    from graspkit.tasks.scene.predictor import make_segmenter

    with pytest.raises(GraspkitError, match="holds no trained segmenter"):
        make_segmenter({"variant": "learned", "learned": {"path": str(tmp_path)}}, True)
    with pytest.raises(GraspkitError, match="learned.module is missing"):
        make_segmenter({"variant": "learned", "learned": {"path": None}}, True)
    with pytest.raises(GraspkitError, match="auto, edge, depth or learned"):
        make_segmenter({"variant": "unet"}, True)


@pytest.mark.slow
def test_renders_are_cached_by_their_settings(tmp_path, monkeypatch):
    """A second datamodule with the same settings reads the cached renders (it renders
    nothing); other settings render again. The crops flip the offsets with the image."""
    from datamodules.clutter_renders import ClutterRenderData

    kw = dict(meshes_dir=ROOT / "data" / "ycb_meshes", scenes=2, val_scenes=1, crop=(64, 64), n_jobs=1,
              cache_dir=str(tmp_path))
    first = ClutterRenderData(**kw)
    first.setup()
    assert first.train_x.shape == (2, 6, 240, 320) and first.train_y.shape == (2, 4, 240, 320)

    def no_render(*a, **k):
        raise AssertionError("rendered again")

    monkeypatch.setattr(ClutterRenderData, "_render", no_render)
    again = ClutterRenderData(**kw)
    again.setup()
    np.testing.assert_array_equal(again.train_x, first.train_x)
    with pytest.raises(AssertionError, match="rendered again"):
        ClutterRenderData(**{**kw, "seed": 1}).setup()
    x, y = first._train[0]
    assert x.shape == (6, 64, 64) and y.shape == (4, 64, 64)
    whole = ClutterRenderData(**{**kw, "crop": None})  # whole images, from the same cache
    whole.setup()
    x, y = whole._train[1]
    assert x.shape == (6, 240, 320) and y.shape == (4, 240, 320)
    image = whole.train_x[1][0].astype(np.float32)  # the height channel, flipped or not: the whole image
    assert any(np.array_equal(x[0].numpy(), image[::r, ::c]) for r in (1, -1) for c in (1, -1))
    with pytest.raises(GraspkitError, match="unknown"):
        ClutterRenderData(**{**kw, "distractors": ("wall", "robot")}).setup()


def test_train_segmenter_script_reports_a_trained_folder_and_refuses_bad_input_in_one_line(tmp_path):
    """scripts/train_segmenter.py: a configured trained folder is reported with its validation
    figures (nothing is trained); a folder without a segmenter and a mistyped override are one line."""
    import json

    from scripts.train_segmenter import main
    from tests.helpers import one_line_error_in_process, run_in_process

    key = "task.runner.segmentation.learned.path"
    empty = tmp_path / "empty"
    empty.mkdir()
    assert "holds no trained segmenter" in one_line_error_in_process(main, f"{key}={empty}")
    assert "error: " in one_line_error_in_process(main, "task.runner.segmentation.learned.no_such_key=1")
    trained = tmp_path / "trained"
    trained.mkdir()
    (trained / "segmenter.onnx").write_bytes(b"")
    (trained / "segmenter.json").write_text(json.dumps({"validation": {"val/fg_iou": 0.847}}))
    proc = run_in_process(main, f"{key}={trained}")
    assert proc.returncode == 0, proc.stderr
    assert str(trained) in proc.stdout and '"val/fg_iou": 0.847' in proc.stdout
