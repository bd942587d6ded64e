"""A learned grasp scorer over sampled 6-DoF candidates (PointNetGPD's shape: a PointNet over the
points in the gripper's frame), with graspkit's marks: each point is observed surface (with its
normal) or unknown space that the swept hand would enter (perception/grasp_candidates.py).

Why a PointNet and not Edge's edge features: the crop is already in the gripper's frame (the
sampler fixes the pose), so a per-point MLP and a max-pool see exactly what decides the grasp,
and it exports to ONNX as plain matrix products: a few hundred candidates score in milliseconds
on 2 CPU threads. Edge's network pools features around approach points over the whole cloud,
which needs radius graphs at plan time.

One input vector per candidate (points x [channels, mask], then the globals); three outputs:
the success probability under VGN's rule, under the strict rule (no contact on the approach,
lifted 2 cm), and the failure cause's probabilities (sim.labels6d SCORER_CAUSES), an auxiliary
head. Targets of -1 (a record that does not say) are left out of their loss.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from models.multi_output import MultiOutputModule

N_CAUSES = 6  # sim.labels6d SCORER_CAUSES


class PointNetScorer(nn.Module):
    def __init__(self, points: int, input_size: int, widths=(64, 128, 256), head: int = 128, n_causes: int = N_CAUSES,
                 dropout: float = 0.2):
        super().__init__()
        self.points = int(points)
        self.channels = 9  # perception.grasp_candidates POINT_CHANNELS and the mask
        self.n_globals = int(input_size) - self.points * self.channels
        if self.n_globals < 0:
            raise ValueError(f"input size {input_size} holds fewer than {points} points of {self.channels} channels")
        layers, c = [], self.channels - 1
        for w in widths:
            layers += [nn.Linear(c, w), nn.ReLU()]
            c = w
        self.point_mlp = nn.Sequential(*layers)
        self.global_mlp = nn.Sequential(nn.Linear(self.n_globals, 32), nn.ReLU())
        self.head = nn.Sequential(nn.Linear(c + 32, head), nn.ReLU(), nn.Dropout(dropout), nn.Linear(head, 2 + n_causes))

    def logits(self, x: torch.Tensor) -> torch.Tensor:
        b = x.shape[0]
        pts = x[:, : self.points * self.channels].reshape(b, self.points, self.channels)
        h = self.point_mlp(pts[..., :-1]) * pts[..., -1:]  # ReLU features >= 0: an empty slot adds nothing to the max
        pooled = h.max(dim=1).values
        return self.head(torch.cat([pooled, self.global_mlp(x[:, self.points * self.channels:])], dim=1))

    def forward(self, x: torch.Tensor):
        z = self.logits(x)
        return torch.sigmoid(z[:, 0]), torch.sigmoid(z[:, 1]), torch.softmax(z[:, 2:], dim=1)


class GraspScorerModule(MultiOutputModule):
    outputs = ("vgn", "strict", "cause")
    predict_chunk = 1024

    def __init__(self, points: int, input_size: int, widths=(64, 64, 128), head: int = 128, dropout: float = 0.2,
                 lr: float = 0.002, weight_decay: float = 1e-4, strict_weight: float = 1.0, cause_weight: float = 0.3):
        super().__init__()
        self.save_hyperparameters()
        self.net = PointNetScorer(points, input_size, tuple(widths), head, N_CAUSES, dropout)

    def forward(self, x):
        return self.net(x)

    def losses(self, batch) -> dict:
        x, y = batch
        z = self.net.logits(x)
        seen = y[:, 0] >= 0
        vgn = F.binary_cross_entropy_with_logits(z[seen, 0], y[seen, 0].float()) if seen.any() else z.sum() * 0.0
        known = y[:, 1] >= 0
        strict = F.binary_cross_entropy_with_logits(z[known, 1], y[known, 1].float()) if known.any() else z.sum() * 0.0
        has_cause = y[:, 2] >= 0
        cause = F.cross_entropy(z[has_cause, 2:], y[has_cause, 2]) if has_cause.any() else z.sum() * 0.0
        hp = self.hparams
        loss = vgn + hp.strict_weight * strict + hp.cause_weight * cause
        return {"loss": loss, "vgn_loss": vgn, "strict_loss": strict, "cause_loss": cause,
                "vgn_accuracy": ((z[seen, 0] > 0) == (y[seen, 0] > 0)).float().mean() if seen.any() else z.sum() * 0.0}
