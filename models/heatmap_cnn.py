"""Heatmap CNN for purpose-based grasp maps (beyond the paper): a U-Net, on the pretrained
EfficientNet-Lite0 encoder (`backbone: efficientnet_lite0`, models/backbones.py) or trained
from scratch (`backbone: scratch`). RGB (optionally + depth) -> one grasp-logit channel per
purpose and one region-logit channel per affordance at the input resolution, plus a
multi-label purpose head on the encoder's pooled deepest features. Augmentation moves images
and label maps with one affine grid."""

from __future__ import annotations

import lightning as L
import torch
import torch.nn.functional as F
from torch import nn

from models import backbones
from models.augment import colour_jitter, random_affine, random_blur
from models.schedules import one_cycle


def _block(cin: int, cout: int) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(cin, cout, 3, padding=1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True),
        nn.Conv2d(cout, cout, 3, padding=1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True),
    )


class UNet(nn.Module):
    def __init__(self, in_channels: int = 3, num_purposes: int = 6, num_regions: int = 7, base: int = 16,
                 depth: int = 3, dropout: float = 0.2):
        super().__init__()
        widths = [base * 2 ** i for i in range(depth + 1)]
        self.num_purposes = num_purposes
        self.down = nn.ModuleList([_block(in_channels, widths[0])] +
                                  [_block(widths[i], widths[i + 1]) for i in range(depth)])
        self.up = nn.ModuleList([nn.ConvTranspose2d(widths[i + 1], widths[i], 2, stride=2) for i in reversed(range(depth))])
        self.dec = nn.ModuleList([_block(2 * widths[i], widths[i]) for i in reversed(range(depth))])
        self.maps = nn.Conv2d(widths[0], num_purposes + num_regions, 1)
        self.purpose = nn.Sequential(nn.Dropout(dropout), nn.Linear(widths[-1], 64), nn.ReLU(inplace=True),
                                     nn.Linear(64, num_purposes))

    def forward(self, x):
        skips = []
        for i, block in enumerate(self.down):
            x = block(x if i == 0 else F.max_pool2d(x, 2))
            skips.append(x)
        purposes = self.purpose(x.mean(dim=(2, 3)))
        for up, dec, skip in zip(self.up, self.dec, reversed(skips[:-1])):
            x = dec(torch.cat([up(x), skip], dim=1))
        maps = self.maps(x)
        return purposes, maps[:, : self.num_purposes], maps[:, self.num_purposes:]


def _conv_bn(cin: int, cout: int) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(cin, cout, 3, padding=1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


def pyramid_decoder(chans: tuple, decoder: tuple) -> tuple[nn.ModuleList, int]:
    """U-Net decoder blocks over a feature pyramid's channels (strides 2-32): one 3x3 conv per
    level on the upsampled features and the skip; returns the blocks and the last width."""
    if len(decoder) != len(chans) - 1:
        raise ValueError(f"decoder needs {len(chans) - 1} widths (strides 16 to 2), not {len(decoder)}")
    blocks, cin = [], chans[-1]
    for skip, width in zip(reversed(chans[:-1]), decoder):
        blocks.append(_conv_bn(cin + skip, width))
        cin = width
    return nn.ModuleList(blocks), cin


def decode_pyramid(feats: list, blocks: nn.ModuleList) -> torch.Tensor:
    """The decoder's output at stride 2: upsample x2, concatenate the skip, conv, per level."""
    y = feats[-1]
    for block, skip in zip(blocks, reversed(feats[:-1])):
        y = F.interpolate(y, size=skip.shape[-2:], mode="bilinear", align_corners=False)
        y = block(torch.cat([y, skip], dim=1))
    return y


class EncoderUNet(nn.Module):
    """U-Net decoder on a pretrained feature pyramid (strides 2-32): at each level, upsample x2,
    concatenate the encoder's skip, one 3x3 conv; the maps come out at stride 2 and are
    upsampled bilinearly to the input size. The purpose head reads the pooled stride-32 features."""

    def __init__(self, in_channels: int = 3, num_purposes: int = 6, num_regions: int = 7,
                 backbone: str = "efficientnet_lite0", decoder: tuple = (96, 64, 32, 24), dropout: float = 0.2,
                 pretrained: bool = True):
        super().__init__()
        self.num_purposes = num_purposes
        self.norm = backbones.normalizer(backbone)
        self.encoder = backbones.FeaturePyramid(backbone, in_channels, pretrained)
        chans = self.encoder.channels  # strides 2, 4, 8, 16, 32
        self.dec, cin = pyramid_decoder(chans, tuple(decoder))
        self.maps = nn.Conv2d(cin, num_purposes + num_regions, 1)
        self.purpose = nn.Sequential(nn.Dropout(dropout), nn.Linear(chans[-1], num_purposes))

    def forward(self, x):
        size = x.shape[-2:]
        feats = self.encoder(self.norm(x))
        purposes = self.purpose(feats[-1].mean(dim=(2, 3)))
        maps = F.interpolate(self.maps(decode_pyramid(feats, self.dec)), size=size, mode="bilinear", align_corners=False)
        return purposes, maps[:, : self.num_purposes], maps[:, self.num_purposes:]


class HeatmapProbabilities(nn.Module):
    """Inference: (purpose probabilities, grasp maps, region maps), all sigmoid."""

    def __init__(self, net: UNet):
        super().__init__()
        self.net = net

    def forward(self, images):
        purposes, grasp, regions = self.net(images)
        return torch.sigmoid(purposes), torch.sigmoid(grasp), torch.sigmoid(regions)


def soft_dice(logits: torch.Tensor, target: torch.Tensor, weight: torch.Tensor | None = None) -> torch.Tensor:
    p = torch.sigmoid(logits)
    inter = (p * target).sum(dim=(2, 3))
    dice = 1 - (2 * inter + 1) / (p.sum(dim=(2, 3)) + target.sum(dim=(2, 3)) + 1)
    if weight is None:
        return dice.mean()
    return (dice * weight).sum() / weight.sum().clamp(min=1)


class HeatmapCNNModule(backbones.BackboneFineTuning, L.LightningModule):
    outputs = ("purposes", "grasp_maps", "regions")

    def __init__(self, in_channels: int = 3, num_purposes: int = 6, num_regions: int = 7, base: int = 16,
                 depth: int = 3, dropout: float = 0.2, lr: float = 3e-3, weight_decay: float = 1e-4,
                 purpose_weight: float = 0.5, region_weight: float = 0.5, rotation_deg: float = 30.0,
                 scale: tuple = (0.8, 1.2), translate: float = 0.1, jitter: float = 0.25, blur: float = 0.0,
                 backbone: str = "scratch", pretrained: bool = True, freeze: bool = False,
                 backbone_lr_scale: float = 0.1, bn_eval: bool = True, decoder: tuple = (96, 64, 32, 24)):
        super().__init__()
        self.save_hyperparameters()
        if backbone == "scratch":
            self.net = UNet(in_channels, num_purposes, num_regions, base, depth, dropout)
        else:
            self.net = EncoderUNet(in_channels, num_purposes, num_regions, backbone, tuple(decoder), dropout, pretrained)
            if freeze:
                self.net.encoder.requires_grad_(False)

    def _backbone(self) -> nn.Module | None:
        return self.net.encoder if isinstance(self.net, EncoderUNet) else None

    def forward(self, images):
        return self.net(images)

    def training_step(self, batch, batch_idx):
        images, purposes, grasp, valid, regions = batch
        h = self.hparams
        images, grasp, regions = random_affine(images, grasp, regions, rotation_deg=h.rotation_deg, scale=tuple(h.scale),
                                               translate=h.translate, hflip=0.5, vflip=0.5)
        if h.jitter:
            rgb = colour_jitter(images[:, :3], h.jitter, h.jitter, h.jitter)
            images = torch.cat([rgb, images[:, 3:]], dim=1)
        if h.blur:
            images = torch.cat([random_blur(images[:, :3], h.blur), images[:, 3:]], dim=1)
        p_logits, g_logits, r_logits = self(images)
        # grasp channels are supervised only for the image's purposes that have a grasp map
        g_bce = F.binary_cross_entropy_with_logits(g_logits, grasp, reduction="none").mean(dim=(2, 3))
        g_loss = (g_bce * valid).sum() / valid.sum().clamp(min=1) + soft_dice(g_logits, grasp, valid)
        r_loss = F.binary_cross_entropy_with_logits(r_logits, regions) + soft_dice(r_logits, regions, regions.amax(dim=(2, 3)))
        p_loss = F.binary_cross_entropy_with_logits(p_logits, purposes)
        loss = g_loss + h.region_weight * r_loss + h.purpose_weight * p_loss
        self.log_dict({"train/loss": loss, "train/grasp_loss": g_loss, "train/region_loss": r_loss,
                       "train/purpose_loss": p_loss}, on_epoch=True, on_step=False, batch_size=len(images))
        return loss

    def inference_module(self) -> nn.Module:
        return HeatmapProbabilities(self.net).eval()

    def predict_outputs(self, images: torch.Tensor) -> dict:
        module = self.inference_module()
        outs = [[], [], []]
        with torch.no_grad():
            for chunk in images.split(16):
                for store, value in zip(outs, module(chunk)):
                    store.append(value)
        purposes, grasp, regions = (torch.cat(o).numpy() for o in outs)
        return {"purposes": purposes, "grasp_maps": grasp, "regions": regions}

    def configure_optimizers(self):
        opt, peaks = self.backbone_optimizer()
        return one_cycle(opt, peaks, self.trainer)
