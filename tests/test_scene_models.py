"""Scene classifiers: BoVW (scikit-learn API) and the crop CNN (forward/backward, ONNX parity),
on real images."""

import numpy as np
import pytest
import torch

from datamodules.image_folders import load_image_folders
from datamodules.scene import images_to_tensor
from models.crop_cnn import CropCNNModule
from models.scene_bovw import BoVWClassifier, describe, to_gray
from tests.helpers import ROOT


@pytest.fixture(scope="module")
def trash():
    return load_image_folders(ROOT / "data" / "trashnet_subset", max_side=128)


def test_image_folders_read_the_vendored_layout(trash):
    assert trash.label_names == ["glass", "metal", "plastic"]
    assert np.bincount(trash.labels).tolist() == [120, 120, 120]
    assert all(im.dtype == np.uint8 and im.ndim == 3 and max(im.shape[:2]) <= 128 for im in trash.images[:10])


@pytest.mark.parametrize("descriptor,detector", [("sift", "dense"), ("sift", "keypoints"), ("orb", "keypoints")])
def test_descriptors(trash, descriptor, detector):
    d = describe(to_gray(trash.images[0], 128), descriptor, detector)
    assert d.ndim == 2 and d.shape[1] == (128 if descriptor == "sift" else 256) and len(d) > 0


@pytest.mark.slow  # SIFT vocabulary on real crops (about 10 s): not in the inner loop
def test_bovw_fit_predict_beats_chance(trash):
    rng = np.random.default_rng(0)
    idx = rng.permutation(len(trash.labels))
    train, test = idx[:150], idx[150:240]
    clf = BoVWClassifier(vocabulary_size=64, max_side=128, step=12).fit(trash.images[train], trash.labels[train])
    proba = clf.predict_proba(trash.images[test])
    assert proba.shape == (90, 3) and np.allclose(proba.sum(1), 1) and np.isfinite(proba).all()
    assert (clf.predict(trash.images[test]) == trash.labels[test]).mean() > 0.45  # chance is 0.33


FRONT_ENDS = ["learned", "oriented_gradients"]


@pytest.mark.parametrize("front_end,mixup,members", [("learned", 0.0, 1), ("oriented_gradients", 0.0, 1),
                                                     ("learned", 0.2, 1), ("oriented_gradients", 0.2, 2)])
def test_crop_cnn_forward_backward(trash, front_end, mixup, members):
    torch.manual_seed(0)
    module = CropCNNModule(num_classes=3, front_end=front_end, mixup=mixup, members=members, widths=(8, 16, 16, 32))
    x = images_to_tensor(trash.images[:4], 64)
    assert x.shape == (4, 3, 64, 64) and 0 <= x.min() and x.max() <= 1
    loss, logits = module.training_loss(x, torch.tensor([0, 1, 2, 0]))
    assert logits.shape == (4, 3) and torch.isfinite(logits).all() and torch.isfinite(loss)
    loss.backward()
    missing = [n for n, p in module.named_parameters() if p.grad is None or not torch.isfinite(p.grad).all()]
    assert not missing


@pytest.mark.parametrize("front_end,members", [(f, 1) for f in FRONT_ENDS] + [("oriented_gradients", 2)])
def test_crop_cnn_onnx_matches_eager(tmp_path, trash, front_end, members):
    from graspkit.export import onnx_session, save_onnx

    torch.manual_seed(0)
    module = CropCNNModule(num_classes=3, front_end=front_end, members=members)
    x = images_to_tensor(trash.images[:5], 64)
    eager = module.inference_module()(x).detach().numpy()
    name = save_onnx(module.inference_module(), x[:2], tmp_path, "images", "probabilities",
                     {"images": {0: "batch"}, "probabilities": {0: "batch"}})
    onnx = onnx_session(tmp_path, name).run(None, {"images": x.numpy()})[0]
    assert onnx.shape == (5, 3) and np.abs(onnx - eager).max() < 1e-5
    assert np.allclose(onnx.sum(1), 1, atol=1e-5)


def test_ensemble_scores_are_the_members_mean_probabilities(trash):
    torch.manual_seed(0)
    module = CropCNNModule(num_classes=3, members=3, widths=(8, 16, 16, 32), tta_flip=False).eval()
    x = images_to_tensor(trash.images[:4], 64)
    with torch.no_grad():
        each = [torch.softmax(m(x), dim=1) for m in module.net.members]
        scores = module.predict_scores(x)
    assert len(each) == 3 and not torch.allclose(each[0], each[1])  # independent initialisations
    assert torch.allclose(scores, torch.stack(each).mean(0), atol=1e-6)
    with pytest.raises(ValueError, match="members"):
        CropCNNModule(num_classes=3, members=0)


def test_oriented_gradients_bin_a_known_edge():
    """A vertical step from dark to bright (gradient along +x) lights the 0-degree bin, not 180."""
    from models.crop_cnn import OrientedGradients

    img = torch.zeros(1, 3, 16, 16)
    img[..., 8:] = 1.0
    bins = OrientedGradients(bins=8)(img)[0, :, 8, 7:9].sum(dim=1)
    assert bins.argmax() == 0 and bins[4] == 0 and bins[0] > 0


def test_keep_aspect_letterboxes_instead_of_stretching():
    """A 40 x 80 (h x w) black image: stretched it fills the square; letterboxed it becomes a
    32-row black band centred between white rows, with its proportions kept."""
    wide = np.zeros((40, 80, 3), np.uint8)
    assert images_to_tensor([wide], 64).max() == 0
    x = images_to_tensor([wide], 64, keep_aspect=True)[0]
    assert x.shape == (3, 64, 64)
    assert (x[:, 16:48] == 0).all() and (x[:, :16] == 1).all() and (x[:, 48:] == 1).all()
    tall = images_to_tensor([np.zeros((80, 40, 3), np.uint8)], 64, keep_aspect=True)[0]
    assert (tall[:, :, 16:48] == 0).all() and (tall[:, :, :16] == 1).all()


def test_bovw_describes_each_training_image_once(monkeypatch):
    """The descriptor memo: a second fit on the same images describes none of them again and
    gives the same model; predicting does not add to the memo."""
    import models.scene_bovw as bovw

    rng = np.random.default_rng(0)
    images = [(rng.random((48, 48, 3)) * 255).astype(np.uint8) for _ in range(6)]
    y = np.array([0, 1] * 3)
    monkeypatch.setattr(bovw, "_MEMO", bovw._DescriptorMemo())
    calls = []
    real = bovw.describe
    monkeypatch.setattr(bovw, "describe", lambda *a, **k: calls.append(1) or real(*a, **k))
    first = bovw.BoVWClassifier(vocabulary_size=8, max_side=48).fit(images, y)
    assert len(calls) == 6
    second = bovw.BoVWClassifier(vocabulary_size=8, max_side=48).fit(images, y)
    assert len(calls) == 6 and np.allclose(first.decision_function(images), second.decision_function(images))
    new = [(rng.random((48, 48, 3)) * 255).astype(np.uint8)]
    second.predict(new)
    second.predict(new)
    assert len(calls) == 8 and len(bovw._MEMO.items) == 6
    small = bovw._DescriptorMemo(max_bytes=1)  # over its budget: the oldest entries go
    small.put("a", np.zeros(4, np.float32))
    small.put("b", np.zeros(4, np.float32))
    assert list(small.items) == [] and small.bytes == 0
