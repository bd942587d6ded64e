"""Crop classifiers: EfficientNet-Lite0 fine-tuned from its ImageNet weights (`backbone:
efficientnet_lite0`, models/backbones.py), or a small residual CNN trained from scratch
(`backbone: scratch`). Inputs are RGB in [0, 1], (N, 3, S, S); normalisation is inside the
network so the exported ONNX model takes plain pixels."""

from __future__ import annotations

import lightning as L
import torch
import torch.nn.functional as F
from torch import nn
from torchmetrics.functional.classification import multiclass_accuracy

from models import backbones
from models.augment import colour_jitter, random_affine, random_blur
from models.schedules import one_cycle

MEAN, STD = (0.5, 0.5, 0.5), (0.25, 0.25, 0.25)


class ResidualBlock(nn.Module):
    def __init__(self, cin: int, cout: int, stride: int):
        super().__init__()
        self.conv1 = nn.Conv2d(cin, cout, 3, stride, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(cout)
        self.conv2 = nn.Conv2d(cout, cout, 3, 1, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(cout)
        self.skip = nn.Identity() if stride == 1 and cin == cout else nn.Sequential(
            nn.Conv2d(cin, cout, 1, stride, bias=False), nn.BatchNorm2d(cout))

    def forward(self, x):
        y = F.relu(self.bn1(self.conv1(x)))
        return F.relu(self.bn2(self.conv2(y)) + self.skip(x))


class OrientedGradients(nn.Module):
    """A fixed (not learned) first layer: Sobel gradients of the gray image, soft-binned into
    `bins` orientation channels (magnitude x max(0, cos(angle - bin angle))^power), the input
    SIFT histograms are built from; the net sees them beside the colour channels. A prior for a net trained from
    scratch on ~30 images per class; everything after it is learned."""

    def __init__(self, bins: int = 8, power: int = 3):
        super().__init__()
        sobel = torch.tensor([[-1.0, 0.0, 1.0], [-2.0, 0.0, 2.0], [-1.0, 0.0, 1.0]]) / 8.0
        self.register_buffer("kernels", torch.stack([sobel, sobel.T]).unsqueeze(1))  # (2, 1, 3, 3): d/dx, d/dy
        angles = torch.arange(bins) * (2 * torch.pi / bins)
        self.register_buffer("directions", torch.stack([angles.cos(), angles.sin()], dim=1))  # (bins, 2)
        self.register_buffer("luma", torch.tensor([0.299, 0.587, 0.114]).view(1, 3, 1, 1))
        self.power, self.out_channels = int(power), bins

    def forward(self, rgb):
        gray = (rgb * self.luma).sum(dim=1, keepdim=True)
        g = F.conv2d(F.pad(gray, (1, 1, 1, 1), mode="replicate"), self.kernels)  # (N, 2, H, W)
        mag = torch.sqrt((g * g).sum(dim=1, keepdim=True) + 1e-8)
        along = torch.einsum("kc,nchw->nkhw", self.directions, g)  # magnitude x cos(angle - bin)
        binned = F.relu(along) ** self.power / mag ** (self.power - 1)
        return binned * 8.0  # ~unit scale for the stem's batch norm


class CropCNN(nn.Module):
    def __init__(self, num_classes: int, widths: tuple = (32, 64, 128, 256), dropout: float = 0.3,
                 front_end: str = "oriented_gradients"):
        super().__init__()
        if front_end not in ("learned", "oriented_gradients"):
            raise ValueError(f"front_end must be learned or oriented_gradients, not {front_end!r}")
        self.register_buffer("mean", torch.tensor(MEAN).view(1, 3, 1, 1))
        self.register_buffer("std", torch.tensor(STD).view(1, 3, 1, 1))
        self.front = OrientedGradients() if front_end == "oriented_gradients" else None
        cin = 3 + (self.front.out_channels if self.front is not None else 0)
        self.stem = nn.Sequential(nn.Conv2d(cin, widths[0], 3, 2, 1, bias=False), nn.BatchNorm2d(widths[0]), nn.ReLU())
        blocks, cin = [], widths[0]
        for i, w in enumerate(widths):
            blocks.append(ResidualBlock(cin, w, 1 if i == 0 else 2))
            cin = w
        self.blocks = nn.Sequential(*blocks)
        self.head = nn.Sequential(nn.Dropout(dropout), nn.Linear(cin, num_classes))

    def forward(self, x):
        if self.front is not None:
            x = torch.cat([self.front(x), (x - self.mean) / self.std], dim=1)
        else:
            x = (x - self.mean) / self.std
        x = self.blocks(self.stem(x))
        return self.head(x.mean(dim=(2, 3)))


class PretrainedCropNet(nn.Module):
    """A pretrained backbone's pooled features -> dropout -> a new linear head."""

    def __init__(self, num_classes: int, backbone: str, dropout: float = 0.3, pretrained: bool = True):
        super().__init__()
        self.norm = backbones.normalizer(backbone)
        self.body = backbones.classifier(backbone, num_classes=0, pretrained=pretrained)
        self.head = nn.Sequential(nn.Dropout(dropout), nn.Linear(self.body.num_features, num_classes))

    def forward(self, x):
        return self.head(self.body(self.norm(x)))


class CropCNNEnsemble(nn.Module):
    """`members` CropCNNs from different initialisations, trained side by side on the same
    batches (each on its own loss). forward gives the log of the members' mean softmax, so a
    softmax of it is the ensemble's probabilities."""

    def __init__(self, members: int, num_classes: int, widths: tuple, dropout: float, front_end: str):
        super().__init__()
        self.members = nn.ModuleList(CropCNN(num_classes, widths, dropout, front_end) for _ in range(members))

    def member_logits(self, x):
        return torch.stack([m(x) for m in self.members])  # (M, N, C)

    def forward(self, x):
        return torch.log_softmax(self.member_logits(x), dim=2).exp().mean(0).clamp_min(1e-12).log()


class SoftmaxWithFlip(nn.Module):
    """Inference: class probabilities averaged over the crop and its mirror image."""

    def __init__(self, net: nn.Module, flip: bool = True):
        super().__init__()
        self.net, self.flip = net, flip

    def forward(self, images):
        p = torch.softmax(self.net(images), dim=1)
        if self.flip:
            p = 0.5 * (p + torch.softmax(self.net(torch.flip(images, dims=[3])), dim=1))
        return p


class CropCNNModule(backbones.BackboneFineTuning, L.LightningModule):
    def __init__(self, num_classes: int, widths: tuple = (32, 64, 128, 256), dropout: float = 0.3,
                 lr: float = 3e-3, weight_decay: float = 5e-4, label_smoothing: float = 0.1,
                 rotation_deg: float = 20.0, scale: tuple = (0.75, 1.25), translate: float = 0.1,
                 vflip: float = 0.0, jitter: float = 0.3, fill: float = 1.0, tta_flip: bool = True,
                 front_end: str = "oriented_gradients", mixup: float = 0.0, members: int = 1,
                 backbone: str = "scratch", pretrained: bool = True, freeze: bool = False,
                 backbone_lr_scale: float = 0.1, bn_eval: bool = True, blur: float = 0.0,
                 head_init: str = "random", probe_weight_decay: float = 1e-3):
        super().__init__()
        self.save_hyperparameters()
        if not isinstance(members, int) or members < 1:
            raise ValueError(f"members must be an integer >= 1, not {members!r}")
        if head_init not in ("random", "probe"):
            raise ValueError(f"head_init must be random or probe, not {head_init!r}")
        if backbone == "scratch":
            shape = (num_classes, tuple(widths), dropout, front_end)
            self.net = CropCNN(*shape) if members == 1 else CropCNNEnsemble(members, *shape)
        else:
            if members != 1:
                raise ValueError("members > 1 is for backbone=scratch")
            self.net = PretrainedCropNet(num_classes, backbone, dropout, pretrained)
            if freeze:
                self.net.body.requires_grad_(False)

    def _backbone(self) -> nn.Module | None:
        return self.net.body if isinstance(self.net, PretrainedCropNet) else None

    def on_fit_start(self) -> None:
        if self.hparams.head_init == "probe" and self._backbone() is not None and not self.trainer.ckpt_path:
            self._fit_probe()

    @torch.no_grad()
    def _features(self, images: torch.Tensor) -> torch.Tensor:
        net = self.net
        was = net.training
        net.eval()
        feats = torch.cat([net.body(net.norm(chunk.to(self.device))) for chunk in images.split(32)])
        self.train(was)  # back to the module's mode, backbone BatchNorm held as configured
        return feats

    def _fit_probe(self, steps: int = 300) -> None:
        """Linear probe, then fine-tune (LP-FT; Kumar et al., ICLR 2022): the new head starts as
        a logistic regression on the frozen backbone's pooled features of the training crops and
        their mirror images, so fine-tuning starts from features and head that agree instead of
        pushing random-head gradients into the pretrained layers."""
        images, y = self.trainer.datamodule.train_set.tensors
        feats = torch.cat([self._features(images), self._features(torch.flip(images, dims=[3]))])
        y = torch.cat([y, y]).to(self.device)
        linear = self.net.head[-1]
        with torch.enable_grad():
            opt = torch.optim.LBFGS(linear.parameters(), lr=1.0, max_iter=steps, line_search_fn="strong_wolfe")

            def closure():
                opt.zero_grad()
                loss = F.cross_entropy(linear(feats), y) + self.hparams.probe_weight_decay * linear.weight.pow(2).sum()
                loss.backward()
                return loss

            opt.step(closure)

    def forward(self, images):
        return self.net(images)

    def _augment(self, images):
        h = self.hparams
        images, = random_affine(images, rotation_deg=h.rotation_deg, scale=tuple(h.scale), translate=h.translate,
                                vflip=h.vflip, fill=h.fill)
        images = colour_jitter(images, h.jitter, h.jitter, h.jitter) if h.jitter else images
        return random_blur(images, h.blur) if h.blur else images

    def training_loss(self, images, y):
        """Augmented (and with `mixup`, mixed) training batch -> (loss, logits)."""
        images = self._augment(images)
        smoothing = self.hparams.label_smoothing
        targets, weights = [y], [1.0]
        if self.hparams.mixup > 0:
            # mixup (Zhang et al. 2018): convex pairs of crops and of their labels, a regulariser
            # for a net trained from scratch on ~30 images per class.
            lam = float(torch.distributions.Beta(self.hparams.mixup, self.hparams.mixup).sample())
            perm = torch.randperm(len(y), device=images.device)
            images = lam * images + (1 - lam) * images[perm]
            targets, weights = [y, y[perm]], [lam, 1 - lam]

        def loss_of(logits):
            return sum(w * F.cross_entropy(logits, t, label_smoothing=smoothing) for w, t in zip(weights, targets))

        if isinstance(self.net, CropCNNEnsemble):  # each member learns on its own loss
            members = self.net.member_logits(images)
            loss = sum(loss_of(m) for m in members)
            return loss, torch.log_softmax(members, dim=2).exp().mean(0).log()
        logits = self(images)
        return loss_of(logits), logits

    def training_step(self, batch, batch_idx):
        images, y = batch
        loss, logits = self.training_loss(images, y)
        self.log_dict({"train/loss": loss, "train/acc": multiclass_accuracy(logits, y, logits.shape[1], average="micro")},
                      on_epoch=True, on_step=False, batch_size=len(y))
        return loss

    def validation_step(self, batch, batch_idx):
        images, y = batch
        logits = self(images)
        self.log_dict({"val/loss": F.cross_entropy(logits, y), "val/acc": multiclass_accuracy(logits, y, logits.shape[1], average="micro")},
                      on_epoch=True, batch_size=len(y))

    def inference_module(self) -> nn.Module:
        return SoftmaxWithFlip(self.net, self.hparams.tta_flip).eval()

    def predict_scores(self, images: torch.Tensor) -> torch.Tensor:
        module = self.inference_module()
        with torch.no_grad():
            return torch.cat([module(chunk) for chunk in images.split(64)])

    def configure_optimizers(self):
        opt, peaks = self.backbone_optimizer()
        return one_cycle(opt, peaks, self.trainer)
