"""The text CNN like timm's model tests: shapes, gradients, no NaNs, ONNX parity, checkpoint."""

import numpy as np
import pytest
import torch

from graspkit import export as ex
from models.text_cnn import TextCNNModule

VOCAB, DIM, LEN = 50, 50, 40


@pytest.fixture(params=["max", "max_mean"])
def module(request):
    torch.manual_seed(0)
    emb = torch.randn(VOCAB, DIM) * 0.1
    return TextCNNModule(emb, num_classes=4, pool=request.param)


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
