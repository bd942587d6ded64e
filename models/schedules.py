"""The learning-rate schedule the image and point models share."""

from __future__ import annotations

import torch


def one_cycle(optimizer, max_lr: float | list[float], trainer, pct_start: float = 0.2) -> dict:
    """OneCycle over the whole fit, stepped per batch. OneCycleLR divides by the length of its
    warm-up phase (`max_lr`: one peak, or one per parameter group), so a very short fit (a smoke test, max_epochs=1 on a few batches) gets a
    schedule of at least the steps that makes that phase non-empty; it then stops early in it."""
    total = int(trainer.estimated_stepping_batches)
    total = max(total, int(2 / pct_start) + 1)
    sched = torch.optim.lr_scheduler.OneCycleLR(optimizer, max_lr=max_lr, total_steps=total, pct_start=pct_start)
    return {"optimizer": optimizer, "lr_scheduler": {"scheduler": sched, "interval": "step"}}
