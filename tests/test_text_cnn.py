"""The text CNN like timm's model tests: shapes, gradients, no NaNs, ONNX parity, checkpoint."""

import numpy as np
import pytest
import torch

from graspkit import export as ex
from models.text_cnn import TextCNNModule

VOCAB, DIM, LEN = 50, 50, 40


@pytest.fixture(params=[("max", 1), ("max_mean", 1), ("max", 3), ("max_mean", 2)],
                ids=lambda p: f"{p[0]}-members{p[1]}")
def module(request):
    torch.manual_seed(0)
    emb = torch.randn(VOCAB, DIM) * 0.1
    pool, members = request.param
    return TextCNNModule(emb, num_classes=4, pool=pool, members=members)


def batch(b=3):
    g = torch.Generator().manual_seed(1)
    ids = torch.randint(1, VOCAB, (b, LEN), generator=g)
    ids[0, 10:] = 0  # padding
    return ids, torch.tensor([0, 1, 2][:b])


def test_forward_shapes_no_nan(module):
    ids, _ = batch()
    out = module(ids)
    assert out.shape == (3, 4) and torch.isfinite(out).all()
    scores = module.predict_scores(ids)
    assert ((scores >= 0) & (scores <= 1)).all()
    empty = torch.zeros(1, LEN, dtype=torch.long)  # a text with no known words
    assert torch.isfinite(module(empty)).all()


def test_padding_does_not_change_prediction(module):
    module.eval()
    ids, _ = batch()
    longer = torch.cat([ids, torch.zeros(3, 20, dtype=torch.long)], dim=1)
    # equal up to float32 convolution round-off over different lengths
    torch.testing.assert_close(module(ids[:1, :10]), module(longer[:1]), atol=1e-3, rtol=1e-3)


def test_backward_every_parameter_gets_gradient(module):
    module.train()
    loss, _ = module._loss(batch())
    loss.backward()
    for name, p in module.named_parameters():
        assert p.grad is not None and torch.isfinite(p.grad).all(), name
        assert p.grad.abs().sum() > 0, name


def test_onnx_parity(module, tmp_path):
    ids, _ = batch()
    artifact = ex.save_onnx(module.inference_module(), ids, tmp_path, "token_ids", "scores",
                            {"token_ids": {0: "batch"}, "scores": {0: "batch"}})
    session = ex.onnx_session(tmp_path, artifact)
    eager = module.inference_module()(ids).detach().numpy()
    for b in (1, 3, 5):  # the batch axis really is dynamic
        x = torch.cat([ids] * 2)[:b].numpy()
        onnx_out = session.run(None, {"token_ids": x})[0]
        np.testing.assert_allclose(onnx_out, module.inference_module()(torch.from_numpy(x)).detach().numpy(), atol=1e-5)
    np.testing.assert_allclose(session.run(None, {"token_ids": ids.numpy()})[0], eager, atol=1e-5)


def test_truncated_onnx_is_refused(module, tmp_path):
    from graspkit.errors import GraspkitError

    ids, _ = batch()
    artifact = ex.save_onnx(module.inference_module(), ids, tmp_path, "token_ids", "scores", {"token_ids": {0: "batch"}})
    data = (tmp_path / artifact).read_bytes()
    (tmp_path / artifact).write_bytes(data[: len(data) // 3])
    with pytest.raises(GraspkitError, match="not a valid ONNX model"):
        ex.onnx_session(tmp_path, artifact)


def test_hparams_exclude_embedding(module):
    assert "embedding_matrix" not in module.hparams
    assert module.hparams["vocab_size"] == VOCAB and module.hparams["embed_dim"] == DIM


def test_trimmed_batches_equal_padded_ones(module):
    """The training collate cuts trailing padding; the net's output must not change."""
    from datamodules.text import trim_padding

    module.eval()
    ids, y = batch()
    trimmed, _ = trim_padding([(ids[i], y[i]) for i in range(len(y))])
    assert trimmed.shape[1] == LEN  # rows 1 and 2 are full length
    short, _ = trim_padding([(ids[0], y[0])])
    assert short.shape[1] == 10
    # equal up to float32 convolution round-off over different lengths
    torch.testing.assert_close(module(short), module(ids[:1]), atol=1e-3, rtol=1e-3)


@pytest.mark.parametrize("pool", ["max", "max_mean"])
def test_ensemble_member_is_a_text_cnn(pool):
    """Member k of the grouped ensemble computes exactly what a TextCNN with member k's slice
    of every weight computes (so an ensemble is M paper CNNs, not a different net)."""
    from models.text_cnn import TextCNN, TextCNNEnsemble

    torch.manual_seed(0)
    M, k, C, H = 3, 1, 64, (64, 32)
    ensemble = TextCNNEnsemble(M, VOCAB, DIM, 4, C, 3, H, pool=pool).eval()
    single = TextCNN(VOCAB, DIM, 4, C, 3, H, pool=pool).eval()
    sliced = {"embedding.weight": ensemble.embedding.weight[:, k * DIM:(k + 1) * DIM]}
    for name, width in (("conv1", C), ("conv2", C), ("dense1", H[0]), ("dense2", H[1]), ("out", 4)):
        layer = getattr(ensemble, name)
        weight = layer.weight[k * width:(k + 1) * width]
        sliced[f"{name}.weight"] = weight if name.startswith("conv") else weight[..., 0]
        sliced[f"{name}.bias"] = layer.bias[k * width:(k + 1) * width]
    single.load_state_dict(sliced)
    ids, _ = batch()
    torch.testing.assert_close(ensemble.member_logits(ids)[k], single(ids), atol=1e-5, rtol=1e-5)
    mean = torch.sigmoid(ensemble.member_logits(ids)).mean(0)
    torch.testing.assert_close(torch.sigmoid(ensemble(ids)), mean, atol=1e-6, rtol=1e-5)


def test_vote_targets_are_the_crowds_fractions(tmp_path):
    """data.vote_targets: a training object's target is its votes / 20, not one-hot."""
    from datamodules.text import TextGraspDataModule
    from tests.helpers import DESCRIPTIONS, VOTES

    dm = TextGraspDataModule(str(DESCRIPTIONS), str(VOTES), vote_targets=True, embeddings="none")
    dm.setup()
    index = np.arange(10)
    targets = dm.target_fractions(dm.texts[index], dm.labels[index])
    np.testing.assert_allclose(targets, dm.dataset.votes[index] / dm.dataset.votes[index].sum(1, keepdims=True))
    np.testing.assert_allclose(targets.sum(1), 1.0)
    plain = TextGraspDataModule(str(DESCRIPTIONS), str(VOTES), embeddings="none")
    plain.setup()
    np.testing.assert_array_equal(plain.target_fractions(plain.texts[index], plain.labels[index]),
                                  np.eye(4)[plain.labels[index]])


@pytest.mark.parametrize("train_documents", ["sources", "object_and_sources"])
def test_train_documents_split_objects_into_descriptions(train_documents):
    """data.train_documents=sources: one training sample per source description, each with its
    object's label; object_and_sources: first the object's whole document (the input seen at test
    time), then its sources. Evaluation inputs stay whole documents."""
    from datamodules.text import TextGraspDataModule
    from tests.helpers import DESCRIPTIONS, VOTES
    from graspkit.errors import GraspkitError

    dm = TextGraspDataModule(str(DESCRIPTIONS), str(VOTES), embeddings="none", train_documents=train_documents)
    dm.setup()
    index = np.arange(6)
    dm.set_fold(dm.texts[index], dm.labels[index])
    whole = int(train_documents == "object_and_sources")
    per_object = np.array([len([t for t in text.split("\n") if t.strip()]) for text in dm.texts[index]]) + whole
    ids, y, target = dm.train_set.tensors
    assert len(y) == per_object.sum() and per_object.sum() > len(index) * (1 + whole)
    np.testing.assert_array_equal(y.numpy(), np.repeat(dm.labels[index], per_object))
    np.testing.assert_array_equal(target.numpy(), np.eye(4)[y.numpy()])
    first = dm.encode(dm.texts[:1])
    assert first.shape == (1, dm.max_len)  # a whole document to predict
    assert torch.equal(ids[:1], first) == bool(whole)  # the whole document is a training sample only then
    with pytest.raises(GraspkitError, match="train_documents"):
        TextGraspDataModule(str(DESCRIPTIONS), str(VOTES), train_documents="paragraphs")
