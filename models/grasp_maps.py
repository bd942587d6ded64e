"""Grasp-map networks for planar grasp detection (the grasp2d task): an image (RGB, or RGB +
depth) -> four maps at the input resolution, [quality, cos 2θ, sin 2θ, opening / width_norm]
(perception/grasp2d.py), as in GG-CNN. Written from the papers' descriptions:

- `GGCNN2` (Morrison, Corke, Leitner, IJRR 2019, "GG-CNN2"): 11x11 and 5x5 convolutions with
  two max-pools, two dilated 5x5 convolutions (dilation 2 and 4), two bilinear x2 upsamplings
  each followed by a 3x3 convolution, and 1x1 output heads; about 66k parameters.
- `GRConvNet` (Kumra, Joshi, Sahin, IROS 2020): a 9x9 convolution, two stride-2 4x4
  convolutions, five residual blocks, two stride-2 transposed convolutions and a 9x9
  convolution, all with BatchNorm; `channels` is the paper's first width (32: residual blocks
  of 128 channels).
- `GraspUNet` (ours): the U-Net decoder of models/heatmap_cnn.py on the pretrained
  EfficientNet-Lite0 feature pyramid (models/backbones.py), maps at stride 2 upsampled bilinearly.

`GraspMapModule` trains any of them on the four maps with the configured regression loss
(GG-CNN: mean squared error; GR-ConvNet: smooth L1). `init_from` starts it from another run's
weights (pre-training on the physics-labelled scenes, then fine-tuning on Cornell).
"""

from __future__ import annotations

import lightning as L
import torch
import torch.nn.functional as F
from torch import nn

from perception.errors import GraspkitError
from models import backbones
from models.augment import colour_jitter
from models.heatmap_cnn import decode_pyramid, pyramid_decoder
from models.schedules import one_cycle

ARCHS = ("ggcnn2", "grconvnet", "unet")


class GGCNN2(nn.Module):
    def __init__(self, in_channels: int = 3, filters: tuple = (16, 16, 32, 16)):
        super().__init__()
        f1, f2, f3, f4 = filters
        relu = nn.ReLU(inplace=True)
        self.features = nn.Sequential(
            nn.Conv2d(in_channels, f1, 11, padding=5), relu,
            nn.Conv2d(f1, f1, 5, padding=2), relu,
            nn.MaxPool2d(2, ceil_mode=True),
            nn.Conv2d(f1, f2, 5, padding=2), relu,
            nn.Conv2d(f2, f2, 5, padding=2), relu,
            nn.MaxPool2d(2, ceil_mode=True),
            nn.Conv2d(f2, f3, 5, dilation=2, padding=4), relu,
            nn.Conv2d(f3, f3, 5, dilation=4, padding=8), relu,
        )
        self.up1 = nn.Sequential(nn.Conv2d(f3, f4, 3, padding=1), relu)
        self.up2 = nn.Sequential(nn.Conv2d(f4, f4, 3, padding=1), relu)
        self.head = nn.Conv2d(f4, 4, 1)
        # He initialisation: with PyTorch's default one, this BatchNorm-free ReLU stack went dead
        # (zero gradients below the dilated layers) within the first epochs on RGB (measured)
        for m in self.modules():
            if isinstance(m, nn.Conv2d) and m is not self.head:
                nn.init.kaiming_normal_(m.weight, nonlinearity="relu")
                nn.init.zeros_(m.bias)

    def forward(self, x):
        size = x.shape[-2:]
        # centred input, as GG-CNN centres its depth images: RGB in [0, 1] -> [-0.5, 0.5]
        y = self.features(torch.cat([x[:, :3] - 0.5, x[:, 3:]], dim=1))
        y = self.up1(F.interpolate(y, scale_factor=2, mode="bilinear", align_corners=False))
        y = self.up2(F.interpolate(y, size=size, mode="bilinear", align_corners=False))
        return self.head(y)


class _Residual(nn.Module):
    def __init__(self, c: int):
        super().__init__()
        self.body = nn.Sequential(nn.Conv2d(c, c, 3, padding=1, bias=False), nn.BatchNorm2d(c), nn.ReLU(inplace=True),
                                  nn.Conv2d(c, c, 3, padding=1, bias=False), nn.BatchNorm2d(c))

    def forward(self, x):
        return F.relu(x + self.body(x))


def _cbr(conv: nn.Module, c: int) -> nn.Sequential:
    return nn.Sequential(conv, nn.BatchNorm2d(c), nn.ReLU(inplace=True))


class GRConvNet(nn.Module):
    def __init__(self, in_channels: int = 3, channels: int = 32, residual_blocks: int = 5, dropout: float = 0.1):
        super().__init__()
        c = channels
        self.encoder = nn.Sequential(
            _cbr(nn.Conv2d(in_channels, c, 9, padding=4, bias=False), c),
            _cbr(nn.Conv2d(c, 2 * c, 4, stride=2, padding=1, bias=False), 2 * c),
            _cbr(nn.Conv2d(2 * c, 4 * c, 4, stride=2, padding=1, bias=False), 4 * c),
            *[_Residual(4 * c) for _ in range(residual_blocks)],
        )
        self.decoder = nn.Sequential(
            _cbr(nn.ConvTranspose2d(4 * c, 2 * c, 4, stride=2, padding=1, bias=False), 2 * c),
            _cbr(nn.ConvTranspose2d(2 * c, c, 4, stride=2, padding=1, bias=False), c),
            _cbr(nn.Conv2d(c, c, 9, padding=4, bias=False), c),
        )
        self.dropout = nn.Dropout(dropout)
        self.head = nn.Conv2d(c, 4, 1)

    def forward(self, x):
        size = x.shape[-2:]
        y = self.decoder(self.encoder(x))
        if y.shape[-2:] != size:  # sides that are not multiples of 4
            y = F.interpolate(y, size=size, mode="bilinear", align_corners=False)
        return self.head(self.dropout(y))


class GraspUNet(nn.Module):
    def __init__(self, in_channels: int = 3, backbone: str = "efficientnet_lite0", decoder: tuple = (96, 64, 32, 24),
                 pretrained: bool = True, dropout: float = 0.1):
        super().__init__()
        self.norm = backbones.normalizer(backbone)
        self.encoder = backbones.FeaturePyramid(backbone, in_channels, pretrained)
        self.dec, cin = pyramid_decoder(self.encoder.channels, tuple(decoder))
        self.dropout = nn.Dropout(dropout)
        self.head = nn.Conv2d(cin, 4, 1)

    def forward(self, x):
        size = x.shape[-2:]
        y = decode_pyramid(self.encoder(self.norm(x)), self.dec)
        return F.interpolate(self.head(self.dropout(y)), size=size, mode="bilinear", align_corners=False)


def build_net(arch: str, in_channels: int, **kw) -> nn.Module:
    if arch == "ggcnn2":
        return GGCNN2(in_channels, tuple(kw.get("filters") or (16, 16, 32, 16)))
    if arch == "grconvnet":
        return GRConvNet(in_channels, int(kw.get("channels", 32)), int(kw.get("residual_blocks", 5)),
                         float(kw.get("dropout", 0.1)))
    if arch == "unet":
        return GraspUNet(in_channels, kw.get("backbone", "efficientnet_lite0"), tuple(kw.get("decoder") or (96, 64, 32, 24)),
                         bool(kw.get("pretrained", True)), float(kw.get("dropout", 0.1)))
    raise ValueError(f"unknown grasp-map architecture {arch!r}; one of {', '.join(ARCHS)}")


def initial_state(path: str, net: nn.Module) -> dict:
    """The net's weights from a grasp2d run's Lightning checkpoint (a .ckpt file, or a run folder:
    its checkpoints/last.ckpt, the final fit on all the run's data), checked against `net`."""
    from pathlib import Path

    file = Path(path)
    if file.is_dir():
        file = file / "checkpoints" / "last.ckpt"
    if not file.is_file():
        raise GraspkitError(f"init_from: no checkpoint at {file}")
    try:
        ckpt = torch.load(file, map_location="cpu", weights_only=True)
    except Exception as exc:  # truncated, or not a checkpoint
        raise GraspkitError(f"init_from: cannot read {file} as a checkpoint ({type(exc).__name__})") from None
    state = {k[len("net."):]: v for k, v in (ckpt.get("state_dict") or {}).items() if k.startswith("net.")}
    own = net.state_dict()
    if set(state) != set(own):
        raise GraspkitError(f"init_from: {file} holds another architecture ({len(state)} tensors, "
                            f"this net has {len(own)}); pre-train with the same model config")
    for k, v in state.items():
        if v.shape != own[k].shape:
            raise GraspkitError(f"init_from: {file} has {k} of shape {tuple(v.shape)}, this net {tuple(own[k].shape)} "
                                "(the input channels: pre-train with the same data.use_depth)")
    return state


class GraspMapModule(backbones.BackboneFineTuning, L.LightningModule):
    outputs = ("maps",)

    def __init__(self, arch: str = "ggcnn2", in_channels: int = 3, loss: str = "mse", lr: float = 1e-3,
                 weight_decay: float = 0.0, jitter: float = 0.2, filters: tuple | None = None, channels: int = 32,
                 residual_blocks: int = 5, dropout: float = 0.1, backbone: str = "efficientnet_lite0",
                 pretrained: bool = True, decoder: tuple | None = None, freeze: bool = False,
                 backbone_lr_scale: float = 0.1, bn_eval: bool = True, init_from: str | None = None):
        super().__init__()
        if loss not in ("mse", "smooth_l1"):
            raise ValueError(f"loss must be mse or smooth_l1, not {loss!r}")
        self.save_hyperparameters()
        self.net = build_net(arch, in_channels, filters=filters, channels=channels, residual_blocks=residual_blocks,
                             dropout=dropout, backbone=backbone, pretrained=pretrained, decoder=decoder)
        if init_from:
            self.net.load_state_dict(initial_state(init_from, self.net))
        if arch == "unet" and freeze:
            self.net.encoder.requires_grad_(False)

    def _backbone(self) -> nn.Module | None:
        return self.net.encoder if isinstance(self.net, GraspUNet) else None

    def forward(self, images):
        return self.net(images)

    def training_step(self, batch, batch_idx):
        images, maps = batch
        if self.hparams.jitter:
            images = torch.cat([colour_jitter(images[:, :3], *(self.hparams.jitter,) * 3), images[:, 3:]], dim=1)
        pred = self(images)
        fn = F.mse_loss if self.hparams.loss == "mse" else F.smooth_l1_loss
        parts = [fn(pred[:, i], maps[:, i]) for i in range(4)]
        loss = sum(parts)
        self.log_dict({"train/loss": loss, "train/quality_loss": parts[0], "train/width_loss": parts[3]},
                      on_epoch=True, on_step=False, batch_size=len(images))
        return loss

    def inference_module(self) -> nn.Module:
        return self.net.eval()

    def predict_outputs(self, images: torch.Tensor) -> dict:
        net = self.inference_module()
        with torch.no_grad():
            maps = torch.cat([net(chunk) for chunk in images.split(16)])
        return {"maps": maps.numpy()}

    def configure_optimizers(self):
        opt, peaks = self.backbone_optimizer()
        return one_cycle(opt, peaks, self.trainer)
