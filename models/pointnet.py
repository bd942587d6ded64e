"""PointNet (Qi et al., CVPR 2017) in a Linear layout: points are (B, N, C) and the shared
per-point MLP is nn.Linear on the last axis (one GEMM of (B*N) x C), which is much faster on
CPUs than the reference Conv1d-over-(B, C, N) layout. Optional input T-Net (3x3). Max pool
over points, then a classifier head. Augmentation (training only): rotation about the table
normal (z), jitter, random point dropout."""

from __future__ import annotations

import math

import lightning as L
import torch
import torch.nn.functional as F
from torch import nn
from torchmetrics.functional.classification import multiclass_accuracy

from models.schedules import one_cycle


class PointMLP(nn.Module):
    """Shared per-point Linear + BatchNorm + ReLU layers over (B, N, C)."""

    def __init__(self, widths: list[int]):
        super().__init__()
        self.linears = nn.ModuleList(nn.Linear(a, b, bias=False) for a, b in zip(widths, widths[1:]))
        self.norms = nn.ModuleList(nn.BatchNorm1d(b) for b in widths[1:])

    def forward(self, x):
        b, n, _ = x.shape
        x = x.reshape(b * n, -1)
        for lin, bn in zip(self.linears, self.norms):
            x = F.relu(bn(lin(x)))
        return x.reshape(b, n, -1)


class TNet(nn.Module):
    def __init__(self, k: int = 3):
        super().__init__()
        self.k = k
        self.mlp = PointMLP([k, 64, 128, 256])
        self.head = nn.Sequential(nn.Linear(256, 128), nn.ReLU(), nn.Linear(128, k * k))
        nn.init.zeros_(self.head[-1].weight)
        nn.init.zeros_(self.head[-1].bias)

    def forward(self, x):
        m = self.head(self.mlp(x).amax(dim=1)).view(-1, self.k, self.k)
        return m + torch.eye(self.k, device=x.device)


class PointNet(nn.Module):
    def __init__(self, num_classes: int, widths: tuple = (64, 128, 512), head: tuple = (256, 128),
                 dropout: float = 0.4, tnet: bool = False):
        super().__init__()
        self.tnet = TNet(3) if tnet else None
        self.mlp = PointMLP([3, *widths])
        layers, cin = [], widths[-1]
        for h in head:
            layers += [nn.Linear(cin, h), nn.BatchNorm1d(h), nn.ReLU(), nn.Dropout(dropout)]
            cin = h
        self.head = nn.Sequential(*layers, nn.Linear(cin, num_classes))

    def forward(self, points):
        if self.tnet is not None:
            points = torch.bmm(points, self.tnet(points))
        return self.head(self.mlp(points).amax(dim=1))


class SoftmaxScores(nn.Module):
    def __init__(self, net):
        super().__init__()
        self.net = net

    def forward(self, points):
        return torch.softmax(self.net(points), dim=1)


class PointNetModule(L.LightningModule):
    def __init__(self, num_classes: int, widths: tuple = (64, 128, 512), head: tuple = (256, 128),
                 dropout: float = 0.4, tnet: bool = False, lr: float = 1e-3, weight_decay: float = 1e-4,
                 rotate: bool = True, jitter: float = 0.01, dropout_points: float = 0.2, label_smoothing: float = 0.1):
        super().__init__()
        self.save_hyperparameters()
        self.net = PointNet(num_classes, tuple(widths), tuple(head), dropout, tnet)

    def forward(self, points):
        return self.net(points)

    def augment(self, points):
        h = self.hparams
        b, n, _ = points.shape
        if h.rotate:
            a = torch.rand(b, device=points.device) * 2 * math.pi
            c, s = torch.cos(a), torch.sin(a)
            R = torch.zeros(b, 3, 3, device=points.device)
            R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1
            points = torch.bmm(points, R)
        if h.jitter:
            points = points + torch.randn_like(points).clamp(-3, 3) * h.jitter
        if h.dropout_points:
            # dropped points are replaced by the first point (the max pool ignores duplicates)
            drop = torch.rand(b, n, 1, device=points.device) < torch.rand(b, 1, 1, device=points.device) * h.dropout_points
            points = torch.where(drop, points[:, :1], points)
        return points

    def training_step(self, batch, batch_idx):
        pool, y = batch  # (B, 2N, 3): a random half of each pool every step
        n = pool.shape[1] // 2
        pts = pool[:, torch.randperm(pool.shape[1], device=pool.device)[:n]]
        logits = self(self.augment(pts))
        loss = F.cross_entropy(logits, y, label_smoothing=self.hparams.label_smoothing)
        self.log_dict({"train/loss": loss, "train/acc": multiclass_accuracy(logits, y, logits.shape[1], average="micro")},
                      on_epoch=True, on_step=False, batch_size=len(y))
        return loss

    def inference_module(self):
        return SoftmaxScores(self.net).eval()

    def predict_scores(self, points: torch.Tensor) -> torch.Tensor:
        module = self.inference_module()
        with torch.no_grad():
            return torch.cat([module(c) for c in points.split(64)])

    def configure_optimizers(self):
        opt = torch.optim.AdamW(self.parameters(), lr=self.hparams.lr, weight_decay=self.hparams.weight_decay)
        return one_cycle(opt, self.hparams.lr, self.trainer)
