"""The tool part model: a PointNet segmenter (Qi et al. 2017's segmentation head) that labels each point
of an observed tool cloud use, handover or neither (perception/tool_parts.py's features and mask).

Each point's local features (a per-point MLP) are max-pooled over the cloud's real points into a global
feature; each point's label comes from its local features beside the global one. The head's first layer
is split into a per-point and a per-cloud linear map (the same function as a linear map of the
concatenation, without copying the global feature to every point), so a cloud of 5,000 points costs
one small MLP per point on 2 CPU threads. The points axis is dynamic in the ONNX export.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from models.multi_output import MultiOutputModule

N_REGIONS = 3


class PointNetSegmenter(nn.Module):
    def __init__(self, channels: int = 6, widths=(32, 64, 128), head: int = 128, n_classes: int = N_REGIONS,
                 dropout: float = 0.1):
        super().__init__()
        self.channels = int(channels)
        layers, c, self.local_size = [], self.channels, 0
        self.stages = nn.ModuleList()
        for w in widths:
            self.stages.append(nn.Sequential(nn.Linear(c, w), nn.ReLU()))
            c = w
            self.local_size += w
        self.global_size = c
        self.head_local = nn.Linear(self.local_size, head)
        self.head_global = nn.Linear(self.global_size, head, bias=False)
        self.head = nn.Sequential(nn.ReLU(), nn.Dropout(dropout), nn.Linear(head, head // 2), nn.ReLU(),
                                  nn.Linear(head // 2, n_classes))

    def logits(self, x: torch.Tensor) -> torch.Tensor:
        """(B, N, channels + 1) -> (B, N, classes); the last input channel is the mask."""
        h, mask = x[..., :self.channels], x[..., self.channels:]
        feats = []
        for stage in self.stages:
            h = stage(h)
            feats.append(h)
        pooled = (h * mask).max(dim=1).values  # ReLU features >= 0: padding adds nothing to the max
        z = self.head_local(torch.cat(feats, dim=-1)) + self.head_global(pooled).unsqueeze(1)
        return self.head(z)

    def forward(self, x: torch.Tensor):
        return (torch.softmax(self.logits(x), dim=-1),)


class ToolPartsModule(MultiOutputModule):
    outputs = ("regions",)
    predict_chunk = 8
    dynamic_axes = {1: "points"}  # beside the batch axis, on the input and the output (LightningEstimator.export)

    def __init__(self, channels: int = 6, widths=(32, 64, 128), head: int = 128, dropout: float = 0.1,
                 lr: float = 0.003, weight_decay: float = 1e-4, class_weights=None):
        super().__init__()
        self.save_hyperparameters()
        self.net = PointNetSegmenter(channels, tuple(widths), head, N_REGIONS, dropout)
        self.register_buffer("class_weights", torch.tensor(list(class_weights or [1.0] * N_REGIONS), dtype=torch.float32))

    def forward(self, x):
        return self.net(x)

    def losses(self, batch) -> dict:
        x, y = batch
        z = self.net.logits(x)
        real = y >= 0  # -1: padding
        loss = F.cross_entropy(z[real], y[real], weight=self.class_weights)
        return {"loss": loss, "accuracy": (z[real].argmax(-1) == y[real]).float().mean()}
