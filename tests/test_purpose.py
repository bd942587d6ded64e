"""Purpose-map task: label decoding on real UMD-i samples, shape context, the Saxena feature
bank, weighted F-measure, the protocol, and each model's fit/predict (and CNN parity)."""

import cv2
import numpy as np
import pytest
import torch

from datamodules.purpose import PurposeDataModule, encode_targets, targets_of
from datamodules.umd import AFFORDANCES, PURPOSES, grasp_map, load_umd, purposes_of
from evaluation.purpose import (balanced_threshold, cell_rates, map_average_precision, mean_rates, purpose_errors,
                                weighted_f_measure)
from evaluation.protocols import CategoryHalves
from models.heatmap_cnn import HeatmapCNNModule
from models.purpose_classical import GraspGLM, PurposeSVM
from perception.shape_context import ShapeContext
from perception.texture_features import LAWS, CellFeatures, filter_bank
from tests.helpers import ROOT

UMD = ROOT / "data" / "umd_i" / "UMD_i.zip"


@pytest.fixture(scope="module")
def umd():
    dm = PurposeDataModule(str(UMD))
    dm.setup()
    return dm


def test_reader_reads_all_94_samples(umd):
    assert len(umd.inputs) == 94 and len(set(umd.categories_)) == 16
    assert umd.labels.shape == (94, 6)


def test_hammer_labels_at_known_pixels():
    hammer = load_umd(UMD, ["hammer"])[0]
    assert hammer.name == "hammer_01" and hammer.rgb.shape == (200, 200, 3)
    r = hammer.rank
    # (x=45, y=45) lies on the wooden handle, (x=120, y=120) on the steel head (looked up by eye)
    assert r[45, 45, AFFORDANCES.index("grasp")] == 1 and r[45, 45, AFFORDANCES.index("pound")] != 1
    assert r[120, 120, AFFORDANCES.index("pound")] == 1 and r[120, 120, AFFORDANCES.index("grasp")] != 1
    assert (r[30, 180] == 0).all()  # blue table: background in every channel
    assert purposes_of(r).tolist() == [p == "pound" for p in PURPOSES]
    g = grasp_map(r, "pound")
    assert g[45, 45] and not g[120, 120]


def test_mug_purposes_and_contain_rule():
    mug = load_umd(UMD, ["mug"])[0]
    t = targets_of(mug.rank)
    assert [p for p, on in zip(PURPOSES, t["purposes"]) if on] == ["contain", "wrap-grasp"]
    # contain: the wrap-grasp region (the body), not the handle
    assert (t["grasp_maps"]["contain"] == (mug.rank[..., 6] == 1)).all()
    bowl = load_umd(UMD, ["bowl"])[0]
    assert targets_of(bowl.rank)["grasp_maps"] == {"contain": None}  # UMD marks no grasp region on bowls


def test_targets_encode_to_tensors(umd):
    purposes, grasp, valid, regions = encode_targets(umd.targets[:6], 32)
    assert purposes.shape == (6, 6) and grasp.shape == (6, 6, 32, 32) and regions.shape == (6, 7, 32, 32)
    assert ((grasp.amax(dim=(2, 3)) > 0) <= (valid > 0)).all()  # no grasp map without a valid flag


@pytest.fixture(scope="module")
def hammer_rgb():
    return load_umd(UMD, ["hammer"])[0].rgb


def test_shape_context_is_a_distribution(hammer_rgb):
    d = ShapeContext()(hammer_rgb)
    assert d.shape == (60,) and np.isclose(d.sum(), 1.0) and (d >= 0).all()


@pytest.mark.parametrize("transform", ["rot90", "rot180", "scale2"])
def test_shape_context_invariance(umd, transform):
    sc = ShapeContext()
    ops = {"rot90": lambda im: np.rot90(im).copy(), "rot180": lambda im: np.rot90(im, 2).copy(),
           "scale2": lambda im: cv2.resize(im, None, fx=2, fy=2, interpolation=cv2.INTER_LINEAR)}
    idx = list(range(0, 94, 6))
    same = [np.abs(sc(umd.inputs[i]) - sc(ops[transform](umd.inputs[i]))).sum() for i in idx]
    different = [np.abs(sc(umd.inputs[i]) - sc(umd.inputs[j])).sum() for i in idx for j in idx if i < j]
    # L1 distance (0..2): measured means 0.13-0.18 under these transforms vs 1.1 between objects
    assert np.mean(same) < 0.3 and np.max(same) < 1.0
    assert np.mean(same) < 0.35 * np.mean(different)


def test_feature_bank_has_51_values_per_cell(hammer_rgb):
    f = CellFeatures()(hammer_rgb)
    assert f.shape == (48, 64, 51) and np.isfinite(f).all()
    assert len(filter_bank()) == 17


def test_feature_bank_against_a_hand_computation():
    rng = np.random.default_rng(0)
    rgb = rng.integers(0, 256, size=(10, 10, 3), dtype=np.uint8)
    bank = CellFeatures(grid_cols=2, grid_rows=2, cell_px=5, scales=(1,), log_energy=False)
    f = bank(rgb)
    y = cv2.cvtColor(rgb, cv2.COLOR_RGB2YCrCb)[:, :, 0].astype(np.float64) / 255.0
    padded = np.pad(y, 2, mode="reflect")  # reflect-101, as the bank
    kernel = np.zeros((5, 5))
    kernel[1:4, 1:4] = LAWS[1]  # filter 1: L3'E3 on Y
    response = np.array([[np.sum(padded[r:r + 5, c:c + 5] * kernel) for c in range(10)] for r in range(10)])
    assert np.isclose(f[0, 0, 1], np.abs(response[:5, :5]).sum(), rtol=1e-5)
    assert np.isclose(f[1, 1, 1], np.abs(response[5:, 5:]).sum(), rtol=1e-5)


def test_metrics_by_hand():
    assert np.allclose(purpose_errors([[1, 0, 0]], [[1, 1, 0]]), [1 / 3])
    t = np.zeros((4, 4), bool)
    t[0, :2] = True
    p = np.zeros((4, 4), bool)
    p[0, 0] = p[3, 3] = True
    fp, fn = cell_rates(t, p)
    assert np.isclose(fp, 1 / 14) and np.isclose(fn, 1 / 2)
    gt = np.zeros((40, 40), bool)
    gt[10:20, 10:20] = True
    assert np.isclose(weighted_f_measure(gt.astype(float), gt), 1.0)
    assert weighted_f_measure(np.zeros((40, 40)), gt) < 1e-6
    assert 0.5 < weighted_f_measure(np.roll(gt, 2, axis=0).astype(float), gt) < 1.0


def test_threshold_rules_and_average_precision_by_hand():
    truth = np.array([[True, True, False, False]])
    score = np.array([[0.9, 0.4, 0.3, 0.1]])
    fp, fn = mean_rates([truth], [score], np.array([0.2, 0.35, 0.5]))
    assert np.allclose(fp, [0.5, 0.0, 0.0]) and np.allclose(fn, [0.0, 0.0, 0.5])
    # FP = FN first at 0.31-0.40 (both 0): the lowest of them is the equal-error threshold
    assert balanced_threshold([truth], [score]) == 0.31
    # two maps, the rates averaged over maps
    fp2, fn2 = mean_rates([truth, ~truth], [score, score], np.array([0.35]))
    assert np.allclose(fp2, [0.5]) and np.allclose(fn2, [0.5])
    # AP: ranking 0.9 (hit), 0.4 (hit) -> 1; a miss ranked first -> (1/2 + 2/3) / 2
    assert map_average_precision(truth, score) == 1.0
    assert np.isclose(map_average_precision(np.array([False, True, True]), np.array([0.9, 0.5, 0.1])), (1 / 2 + 2 / 3) / 2)
    assert np.isnan(map_average_precision(np.zeros(3, bool), np.ones(3)))


def test_grasp_glm_reuses_its_training_features_and_does_not_export_them(umd):
    glm = GraspGLM(features={"grid_cols": 16, "grid_rows": 12, "cell_px": 5})
    train = _split(umd).train[::4]
    glm.fit(umd.inputs[train], umd.targets[train])
    assert len(glm._fit_cache) == len(train) and "_fit_cache" not in glm.__getstate__()
    again = glm.predict_outputs(umd.inputs[train[:3]])["grasp_maps"]
    fresh = GraspGLM(**glm.get_params())
    fresh.__dict__.update({k: v for k, v in glm.__getstate__().items() if k.endswith("_") and not k.startswith("_")})
    np.testing.assert_allclose(fresh.predict_outputs(umd.inputs[train[:3]])["grasp_maps"], again)


def test_category_halves_protocol(umd):
    splits = list(CategoryHalves(4, seed=0).splits(groups=umd.categories_))
    assert len(splits) == 4
    for s in splits:
        assert not set(s.train) & set(s.test)
        for cat in set(umd.categories_):
            n = (umd.categories_ == cat).sum()
            assert (umd.categories_[s.test] == cat).sum() == n // 2
    assert not all((a.test == b.test).all() for a, b in zip(splits, splits[1:]))


def _split(umd):
    return next(iter(CategoryHalves(1, seed=0).splits(groups=umd.categories_)))


def test_purpose_svm_fit_predict(umd):
    s = _split(umd)
    svm = PurposeSVM().fit(umd.inputs[s.train], umd.targets[s.train])
    scores = svm.predict_outputs(umd.inputs[s.test])["purposes"]
    assert scores.shape == (len(s.test), 6) and ((0 <= scores) & (scores <= 1)).all()
    err = purpose_errors(umd.labels[s.test], scores >= 0.5).mean()
    assert err < 0.3  # all-negative guessing makes ~0.22 here; a broken model makes far more


@pytest.mark.slow  # the GLM over every image's cells (about 10 s): not in the inner loop
def test_grasp_glm_fit_predict(umd):
    s = _split(umd)
    glm = GraspGLM(features={"grid_cols": 32, "grid_rows": 24, "cell_px": 5}).fit(umd.inputs[s.train], umd.targets[s.train])
    maps = glm.predict_outputs(umd.inputs[s.test])["grasp_maps"]
    assert maps.shape == (len(s.test), 6, 24, 32) and ((0 <= maps) & (maps <= 1)).all()
    # the map is higher on the true grasp region than off it, on average over test images
    from perception.texture_features import cell_labels

    inside, outside = [], []
    for i, idx in enumerate(s.test):
        for p, m in umd.targets[idx]["grasp_maps"].items():
            if m is not None:
                lab = cell_labels(m, 32, 24)
                inside.append(maps[i, PURPOSES.index(p)][lab].mean())
                outside.append(maps[i, PURPOSES.index(p)][~lab].mean())
    print(np.mean(inside), np.mean(outside))
    assert np.mean(inside) > 1.5 * np.mean(outside)


def test_heatmap_cnn_forward_backward(umd):
    torch.manual_seed(0)
    module = HeatmapCNNModule(base=8)
    x = umd.encode(umd.inputs[:4])
    purposes, grasp, regions = module(x)
    assert purposes.shape == (4, 6) and grasp.shape == (4, 6, 64, 64) and regions.shape == (4, 7, 64, 64)
    batch = (x, *encode_targets(umd.targets[:4], 64))


    module.log_dict = lambda *a, **k: None  # no Trainer attached: logging is a no-op here
    loss = module.training_step(batch, 0)
    assert torch.isfinite(loss)
    loss.backward()
    missing = [n for n, p in module.named_parameters() if p.grad is None or not torch.isfinite(p.grad).all()]
    assert not missing


def test_heatmap_cnn_onnx_matches_eager(tmp_path, umd):
    from graspkit.export import onnx_session, save_onnx

    torch.manual_seed(0)
    module = HeatmapCNNModule(base=8)
    x = umd.encode(umd.inputs[:3])
    eager = [t.detach().numpy() for t in module.inference_module()(x)]
    name = save_onnx(module.inference_module(), x[:2], tmp_path, "images", ["purposes", "grasp_maps", "regions"],
                     {"images": {0: "batch"}, "purposes": {0: "batch"}, "grasp_maps": {0: "batch"}, "regions": {0: "batch"}})
    onnx = onnx_session(tmp_path, name).run(None, {"images": x.numpy()})
    for a, b in zip(eager, onnx):
        assert a.shape == b.shape and np.abs(a - b).max() < 1e-5


def test_heatmap_cnn_with_depth_channel():
    dm = PurposeDataModule(str(UMD), categories=["hammer", "mug"], use_depth=True)
    dm.setup()
    assert dm.in_channels == 4 and dm.inputs[0].shape[-1] == 4
    x = dm.encode(dm.inputs[:2])
    assert x.shape == (2, 4, 64, 64) and torch.isfinite(x).all()
    assert x[:, 3].abs().sum() > 0  # real depth readings, relative to the object
    purposes, grasp, regions = HeatmapCNNModule(in_channels=4, base=8)(x)
    assert grasp.shape == (2, 6, 64, 64)
