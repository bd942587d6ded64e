"""GloVe text CNN (the paper's Sec. IV-E.3): embedding initialised from GloVe, two 1-D
convolutions, global max pooling, three dense layers; ReLU everywhere but the sigmoid output
layer; Adam. Trained with binary cross-entropy on one-hot targets, as a sigmoid output implies."""

from __future__ import annotations

import lightning as L
import torch
import torch.nn.functional as F
from torch import nn


def masked_peak(x: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Global max pool over real tokens only, (B, C, L) -> (B, C); a text with no tokens pools
    to zeros, not to -inf."""
    peak = x.masked_fill(~mask, torch.finfo(x.dtype).min).amax(dim=2)
    return torch.where(torch.isfinite(peak) & (peak > torch.finfo(x.dtype).min), peak, torch.zeros_like(peak))


class TextCNN(nn.Module):
    def __init__(self, vocab_size: int, embed_dim: int, num_classes: int, channels: int = 64,
                 kernel_size: int = 3, hidden: tuple[int, int] = (64, 32), dropout: float = 0.3,
                 pool: str = "max"):
        super().__init__()
        if pool not in ("max", "max_mean"):
            raise ValueError(f"pool must be max or max_mean, not {pool!r}")
        self.pool = pool
        self.embedding = nn.Embedding(vocab_size, embed_dim, padding_idx=0)
        self.conv1 = nn.Conv1d(embed_dim, channels, kernel_size, padding=kernel_size // 2)
        self.conv2 = nn.Conv1d(channels, channels, kernel_size, padding=kernel_size // 2)
        self.dense1 = nn.Linear(channels * (2 if pool == "max_mean" else 1), hidden[0])
        self.dense2 = nn.Linear(hidden[0], hidden[1])
        self.out = nn.Linear(hidden[1], num_classes)
        self.dropout = nn.Dropout(dropout)

    def forward(self, ids: torch.Tensor) -> torch.Tensor:
        """Token ids (B, L) -> logits (B, C); apply sigmoid for the paper's output layer."""
        mask = (ids != 0).unsqueeze(1)  # padding must not win the max pool
        x = self.embedding(ids).transpose(1, 2)
        x = F.relu(self.conv1(x)) * mask  # padded positions stay zero, so padding never matters
        x = F.relu(self.conv2(x))
        peak = masked_peak(x, mask)
        if self.pool == "max_mean":  # beyond the paper: how often a feature fires, beside its peak
            count = mask.sum(dim=2).clamp(min=1)
            x = torch.cat([peak, (x * mask).sum(dim=2) / count], dim=1)
        else:
            x = peak
        x = self.dropout(F.relu(self.dense1(x)))
        x = F.relu(self.dense2(x))
        return self.out(x)


class TextCNNEnsemble(nn.Module):
    """`members` TextCNNs from different initialisations, trained side by side on the same
    batches; the ensemble's score is their mean sigmoid score. With ~90 training documents a
    single net's out-of-fold accuracy swings by a few points from seed to seed; averaging
    members removes most of that variance.

    The members run as one net: their embeddings side by side in one table, every layer a
    grouped convolution (groups = members; the dense layers as 1x1 convolutions). Member m is
    exactly a TextCNN (its own slice of every weight). On CPU this is not cheaper per member
    than separate nets (measured: the grouped convolution backward dominates a step), only
    simpler to train and export as one module."""

    def __init__(self, members: int, vocab_size: int, embed_dim: int, num_classes: int, channels: int = 64,
                 kernel_size: int = 3, hidden: tuple[int, int] = (64, 32), dropout: float = 0.3,
                 pool: str = "max"):
        super().__init__()
        if pool not in ("max", "max_mean"):
            raise ValueError(f"pool must be max or max_mean, not {pool!r}")
        M, self.n, self.pool, self.num_classes = members, members, pool, num_classes
        self.embedding = nn.Embedding(vocab_size, M * embed_dim, padding_idx=0)
        self.conv1 = nn.Conv1d(M * embed_dim, M * channels, kernel_size, padding=kernel_size // 2, groups=M)
        self.conv2 = nn.Conv1d(M * channels, M * channels, kernel_size, padding=kernel_size // 2, groups=M)
        pooled = channels * (2 if pool == "max_mean" else 1)
        self.dense1 = nn.Conv1d(M * pooled, M * hidden[0], 1, groups=M)
        self.dense2 = nn.Conv1d(M * hidden[0], M * hidden[1], 1, groups=M)
        self.out = nn.Conv1d(M * hidden[1], M * num_classes, 1, groups=M)
        self.dropout = nn.Dropout(dropout)

    def member_logits(self, ids: torch.Tensor) -> torch.Tensor:
        """Token ids (B, L) -> every member's logits (M, B, C)."""
        mask = (ids != 0).unsqueeze(1)
        x = self.embedding(ids).transpose(1, 2)
        x = F.relu(self.conv1(x)) * mask
        x = F.relu(self.conv2(x))
        peak = masked_peak(x, mask)
        if self.pool == "max_mean":  # per member: its peaks, then its means
            mean = (x * mask).sum(dim=2) / mask.sum(dim=2).clamp(min=1)
            B = ids.shape[0]
            x = torch.cat([peak.view(B, self.n, -1), mean.view(B, self.n, -1)], dim=2).reshape(B, -1)
        else:
            x = peak
        x = self.dropout(F.relu(self.dense1(x.unsqueeze(2))))
        x = F.relu(self.dense2(x))
        logits = self.out(x).view(ids.shape[0], self.n, self.num_classes)
        return logits.transpose(0, 1)

    def forward(self, ids: torch.Tensor) -> torch.Tensor:
        """Log-odds of the members' mean sigmoid score, so sigmoid(forward) is the ensemble."""
        mean = torch.sigmoid(self.member_logits(ids)).mean(0).clamp(1e-7, 1 - 1e-7)
        return torch.log(mean) - torch.log1p(-mean)


class SigmoidScores(nn.Module):
    """Eager/ONNX inference head: ids -> sigmoid scores (the paper's output layer)."""

    def __init__(self, net: nn.Module):
        super().__init__()
        self.net = net

    def forward(self, ids):
        return torch.sigmoid(self.net(ids))


class TextCNNModule(L.LightningModule):
    def __init__(self, embedding_matrix: torch.Tensor, num_classes: int = 4, channels: int = 64,
                 kernel_size: int = 3, hidden: tuple = (64, 32), dropout: float = 0.3, lr: float = 2e-3,
                 weight_decay: float = 0.0, freeze_embedding: bool = False, token_dropout: float = 0.0,
                 pool: str = "max", members: int = 1):
        super().__init__()
        # The embedding matrix lives in the state_dict, not in hparams (keeps .ckpt loadable
        # with weights_only=True and small).
        self.save_hyperparameters(ignore=["embedding_matrix"])
        self.hparams["vocab_size"], self.hparams["embed_dim"] = map(int, embedding_matrix.shape)
        if not isinstance(members, int) or members < 1:
            raise ValueError(f"members must be an integer >= 1, not {members!r}")
        shape = dict(vocab_size=int(embedding_matrix.shape[0]), embed_dim=int(embedding_matrix.shape[1]),
                     num_classes=num_classes, channels=channels, kernel_size=kernel_size, hidden=tuple(hidden),
                     dropout=dropout, pool=pool)
        self.net = TextCNN(**shape) if members == 1 else TextCNNEnsemble(members, **shape)
        with torch.no_grad():  # every member starts from GloVe
            self.net.embedding.weight.copy_(torch.as_tensor(embedding_matrix, dtype=torch.float32).repeat(1, members))
        self.net.embedding.weight.requires_grad_(not freeze_embedding)

    def forward(self, ids):
        return self.net(ids)

    def _loss(self, batch):
        ids, y, *soft = batch  # soft: per-class target scores (one-hot or vote fractions)
        if self.training and self.hparams.token_dropout > 0:
            # Word dropout: each epoch sees a different subset of every description's words,
            # which regularises a CNN trained on ~90 documents.
            keep = torch.rand(ids.shape, device=ids.device) >= self.hparams.token_dropout
            ids = ids * keep
        if isinstance(self.net, TextCNNEnsemble):  # each member learns on its own loss
            members = self.net.member_logits(ids)
            target = (soft[0] if soft else F.one_hot(y, members.shape[-1]).float()).expand_as(members)
            loss = F.binary_cross_entropy_with_logits(members, target) * members.shape[0]
            logits = torch.sigmoid(members).mean(0)
        else:
            logits = self(ids)
            target = soft[0] if soft else F.one_hot(y, logits.shape[1]).float()
            loss = F.binary_cross_entropy_with_logits(logits, target)
        acc = (logits.argmax(1) == y).float().mean()
        return loss, acc

    def training_step(self, batch, batch_idx):
        loss, acc = self._loss(batch)
        self.log_dict({"train/loss": loss, "train/acc": acc}, on_epoch=True, on_step=False, batch_size=len(batch[1]))
        return loss

    def validation_step(self, batch, batch_idx):
        loss, acc = self._loss(batch)
        self.log_dict({"val/loss": loss, "val/acc": acc}, on_epoch=True, batch_size=len(batch[1]))

    def predict_scores(self, ids: torch.Tensor) -> torch.Tensor:
        self.eval()
        with torch.no_grad():
            return torch.sigmoid(self(ids))

    def inference_module(self) -> nn.Module:
        return SigmoidScores(self.net).eval()

    def configure_optimizers(self):
        params = [p for p in self.parameters() if p.requires_grad]
        return torch.optim.Adam(params, lr=self.hparams.lr, weight_decay=self.hparams.weight_decay)
