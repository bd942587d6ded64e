"""Batched, vectorised augmentation on tensors (one affine grid per sample), so images and
their per-pixel labels get exactly the same geometric transform; colour jitter on images only.
Runs inside training_step: no per-sample Python transforms on 2 CPU cores."""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F


def random_affine(images: torch.Tensor, *label_maps: torch.Tensor, rotation_deg: float = 15.0,
                  scale: tuple[float, float] = (0.85, 1.15), translate: float = 0.1, hflip: float = 0.5,
                  vflip: float = 0.0, fill: float = 0.0):
    """images (N,C,H,W) float; label_maps (N,K,H,W) float, resampled with nearest neighbours
    (fill 0 = background outside the image). Returns (images, *label_maps)."""
    n, device = images.shape[0], images.device
    angle = (torch.rand(n, device=device) * 2 - 1) * math.radians(rotation_deg)
    s = torch.empty(n, device=device).uniform_(*scale)
    sx = torch.where(torch.rand(n, device=device) < hflip, -1.0, 1.0) / s
    sy = torch.where(torch.rand(n, device=device) < vflip, -1.0, 1.0) / s
    cos, sin = torch.cos(angle), torch.sin(angle)
    theta = torch.zeros(n, 2, 3, device=device)
    theta[:, 0, 0], theta[:, 0, 1] = cos * sx, -sin * sy
    theta[:, 1, 0], theta[:, 1, 1] = sin * sx, cos * sy
    theta[:, :, 2] = (torch.rand(n, 2, device=device) * 2 - 1) * translate * 2
    grid = F.affine_grid(theta, list(images.shape), align_corners=False)
    # Fill outside the image with `fill` (white for crops on white boards would be 1.0).
    out = F.grid_sample(images - fill, grid, mode="bilinear", padding_mode="zeros", align_corners=False) + fill
    maps = [F.grid_sample(m, grid, mode="nearest", padding_mode="zeros", align_corners=False) for m in label_maps]
    return (out, *maps)


def colour_jitter(images: torch.Tensor, brightness: float = 0.25, contrast: float = 0.25,
                  saturation: float = 0.25) -> torch.Tensor:
    """Per-sample brightness, contrast and saturation factors in [1-x, 1+x]; images in [0, 1]."""
    n = images.shape[0]
    shape = (n, 1, 1, 1)

    def factor(x):
        return 1.0 + (torch.rand(shape, device=images.device) * 2 - 1) * x

    out = images * factor(brightness)
    mean = out.mean(dim=(1, 2, 3), keepdim=True)
    out = (out - mean) * factor(contrast) + mean
    gray = out.mean(dim=1, keepdim=True)
    out = (out - gray) * factor(saturation) + gray
    return out.clamp(0.0, 1.0)


def random_blur(images: torch.Tensor, max_sigma: float) -> torch.Tensor:
    """Gaussian blur with a per-sample sigma in [0, max_sigma] pixels (defocus, other cameras'
    resolution); separable, one grouped convolution per axis."""
    n, c = images.shape[:2]
    radius = max(1, math.ceil(2 * max_sigma))
    sigma = torch.rand(n, device=images.device).mul_(max_sigma).clamp_min_(1e-3)
    x = torch.arange(-radius, radius + 1, device=images.device, dtype=images.dtype)
    k = torch.exp(-0.5 * (x[None] / sigma[:, None]) ** 2)
    k = (k / k.sum(dim=1, keepdim=True)).repeat_interleave(c, dim=0)  # (n*c, 2r+1)
    flat = images.reshape(1, n * c, *images.shape[2:])
    flat = F.conv2d(F.pad(flat, (radius, radius, 0, 0), mode="replicate"), k[:, None, None, :], groups=n * c)
    flat = F.conv2d(F.pad(flat, (0, 0, radius, radius), mode="replicate"), k[:, None, :, None], groups=n * c)
    return flat.reshape(images.shape)
