"""VGN's volumetric grasping network (Breyer et al., CoRL 2020, `vgn/networks.py` ConvNet),
written from the paper and its code's layer list, as a LightningModule.

In: a (1, 40, 40, 40) TSDF of the 0.30 m workspace (perception.tsdf.vgn_grid). Out, per voxel: a
grasp quality (sigmoid), an orientation (a unit quaternion, xyzw, of graspkit's grasp frame: x
closing, z approach) and an opening in voxels. A 3-layer strided encoder (16, 32, 64 filters;
kernels 5, 3, 3), a decoder of convolutions and trilinear upsampling back to 40^3 (64, 32, 16;
kernels 3, 3, 5), three 5^3 heads.

VGN's losses, only at the voxels where a grasp was executed: binary cross-entropy on the quality
for successes and failures; for the successes, 1 - |<q, q*>| to the nearer of the grasp's two
quaternions (the finger orders, a half turn about the approach, count as one) and 0.01 x the
squared opening error (voxels).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from models.multi_output import MultiOutputModule


def _conv(cin: int, cout: int, k: int, stride: int = 1) -> nn.Conv3d:
    return nn.Conv3d(cin, cout, k, stride=stride, padding=k // 2)


class VGNNet(nn.Module):
    """`decoder_kernels` and `head_kernel`: VGN's (3, 3, 5) and 5; the 20^3 and 40^3 layers hold 90 %
    of its 2.8 GFLOP per scene, so 3 there is a third of the time (benchmarks/grasp6d_benchmark.py)."""

    def __init__(self, encoder: tuple = (16, 32, 64), decoder: tuple = (64, 32, 16), resolution: int = 40,
                 decoder_kernels: tuple = (3, 3, 5), head_kernel: int = 5):
        super().__init__()
        e, d, k = list(encoder), list(decoder), list(decoder_kernels)
        self.resolution = int(resolution)
        self.enc = nn.ModuleList([_conv(1, e[0], 5, 2), _conv(e[0], e[1], 3, 2), _conv(e[1], e[2], 3, 2)])
        self.dec = nn.ModuleList([_conv(e[2], d[0], k[0]), _conv(d[0], d[1], k[1]), _conv(d[1], d[2], k[2])])
        self.quality = _conv(d[2], 1, head_kernel)
        self.rotation = _conv(d[2], 4, head_kernel)
        self.width = _conv(d[2], 1, head_kernel)

    def forward(self, x):
        for conv in self.enc:
            x = F.relu(conv(x))
        r = self.resolution
        for conv, size in zip(self.dec, (r // 4, r // 2, r)):  # 5 -> 10 -> 20 -> 40
            x = F.interpolate(F.relu(conv(x)), size=(size,) * 3, mode="trilinear", align_corners=False)
        return torch.sigmoid(self.quality(x)), F.normalize(self.rotation(x), dim=1), self.width(x)


class VGNModule(MultiOutputModule):
    outputs = ("quality", "rotation", "width")

    def __init__(self, resolution: int = 40, encoder: tuple = (16, 32, 64), decoder: tuple = (64, 32, 16),
                 decoder_kernels: tuple = (3, 3, 5), head_kernel: int = 5, lr: float = 3e-4, weight_decay: float = 0.0,
                 width_weight: float = 0.01, positive_weight: float = 1.0):
        super().__init__()
        self.save_hyperparameters()
        self.net = VGNNet(tuple(encoder), tuple(decoder), resolution, tuple(decoder_kernels), int(head_kernel))

    def forward(self, grids):
        return self.net(grids)

    def losses(self, batch) -> dict:
        """VGN's losses at the executed grasps' voxels: `batch` holds the grids (B, 1, R, R, R) and per
        grasp its scene in the batch, voxel index, label, two quaternions and opening (voxels)."""
        grids, scene, idx, label, quats, width = batch
        q, rot, w = self(grids)
        x, y, z = idx[:, 0], idx[:, 1], idx[:, 2]
        q = q[scene, 0, x, y, z].clamp(1e-6, 1 - 1e-6)
        rot = rot[scene, :, x, y, z]
        w = w[scene, 0, x, y, z]
        weight = torch.where(label > 0.5, torch.full_like(label, self.hparams.positive_weight), torch.ones_like(label))
        qual = F.binary_cross_entropy(q, label, weight=weight)
        pos = label > 0.5
        if pos.any():
            d = torch.stack([1.0 - torch.abs((rot[pos] * quats[pos, k]).sum(1)) for k in (0, 1)])
            rot_loss = d.min(0).values.mean()
            width_loss = F.mse_loss(w[pos], width[pos])
        else:
            rot_loss = width_loss = q.sum() * 0.0
        loss = qual + pos.float().mean() * (rot_loss + self.hparams.width_weight * width_loss)
        accuracy = ((q > 0.5) == pos).float().mean()
        return {"loss": loss, "quality_loss": qual, "rotation_loss": rot_loss, "width_loss": width_loss,
                "accuracy": accuracy}

    def validation_step(self, batch, batch_idx):
        parts = self.losses(batch)
        self.log_dict({f"val/{k}": v for k, v in parts.items()}, on_epoch=True, batch_size=len(batch[0]))
