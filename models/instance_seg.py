"""A class-agnostic instance segmenter for table captures (issue: scene parsing on other rigs):
a small U-Net from the depth channels (optionally + RGB) of perception/instance_seg.py to a
foreground logit, an object-centre heatmap and centre offsets (Panoptic-DeepLab's heads;
UOIS-Net's role: depth in, objects out, no classes). Losses: binary cross-entropy on the
foreground (plus, with `dice_weight`, soft Dice against the class imbalance), Panoptic-DeepLab's
weighted MSE on the heatmap, L1 on the offsets of object pixels."""

from __future__ import annotations

import lightning as L
import torch
import torch.nn.functional as F
from torch import nn

from models.heatmap_cnn import _block
from models.schedules import one_cycle


class InstanceUNet(nn.Module):
    def __init__(self, in_channels: int = 6, base: int = 16, depth: int = 4):
        super().__init__()
        widths = [base * 2 ** min(i, 3) for i in range(depth + 1)]
        self.down = nn.ModuleList([_block(in_channels, widths[0])] + [_block(widths[i], widths[i + 1]) for i in range(depth)])
        self.up = nn.ModuleList([nn.ConvTranspose2d(widths[i + 1], widths[i], 2, stride=2) for i in reversed(range(depth))])
        self.dec = nn.ModuleList([_block(2 * widths[i], widths[i]) for i in reversed(range(depth))])
        self.head = nn.Conv2d(widths[0], 4, 1)  # foreground logit, centre heatmap, dx, dy

    def forward(self, x):
        skips = []
        for i, block in enumerate(self.down):
            x = block(x if i == 0 else F.max_pool2d(x, 2))
            skips.append(x)
        for up, dec, skip in zip(self.up, self.dec, reversed(skips[:-1])):
            x = dec(torch.cat([up(x), skip], dim=1))
        return self.head(x)


class InstanceSegModule(L.LightningModule):
    def __init__(self, in_channels: int = 6, base: int = 16, depth: int = 4, lr: float = 3e-3,
                 weight_decay: float = 1e-4, heat_weight: float = 200.0, offset_weight: float = 1.0,
                 dice_weight: float = 0.0):
        super().__init__()
        self.save_hyperparameters()
        self.net = InstanceUNet(in_channels, base, depth)

    def forward(self, x):
        return self.net(x)

    def losses(self, maps: torch.Tensor, target: torch.Tensor) -> dict:
        fg = target[:, 0]
        bce = F.binary_cross_entropy_with_logits(maps[:, 0], fg)
        heat = F.mse_loss(maps[:, 1], target[:, 1])
        off = (F.l1_loss(maps[:, 2:], target[:, 2:], reduction="none").sum(1) * fg).sum() / fg.sum().clamp(min=1)
        total = bce + self.hparams.heat_weight * heat + self.hparams.offset_weight * off
        parts = {"loss": total, "fg": bce, "heat": heat, "offset": off}
        if self.hparams.get("dice_weight", 0.0):  # objects are ~5 % of a capture's pixels
            from models.heatmap_cnn import soft_dice

            parts["dice"] = soft_dice(maps[:, :1], target[:, :1])
            parts["loss"] = total + self.hparams.dice_weight * parts["dice"]
        return parts

    def training_step(self, batch, batch_idx):
        x, y = batch
        parts = self.losses(self(x), y)
        self.log_dict({f"train/{k}": v for k, v in parts.items()}, prog_bar=False, on_epoch=True, on_step=False,
                      batch_size=len(x))
        return parts["loss"]

    def validation_step(self, batch, batch_idx):
        x, y = batch
        maps = self(x)
        parts = self.losses(maps, y)
        pred = maps[:, 0] > 0
        fg = y[:, 0] > 0.5
        iou = (pred & fg).sum() / (pred | fg).sum().clamp(min=1)
        self.log_dict({"val/loss": parts["loss"], "val/fg_iou": iou}, prog_bar=True, batch_size=len(x))

    def inference_module(self) -> nn.Module:
        return self.net

    def configure_optimizers(self):
        opt = torch.optim.AdamW(self.parameters(), lr=self.hparams.lr, weight_decay=self.hparams.weight_decay)
        return one_cycle(opt, self.hparams.lr, self.trainer)
