"""What the nets with several named outputs share (the volumetric grasp net, the grasp scorer):
their training step logs every part of `losses`, prediction runs the eval-mode net in chunks and
names its outputs, and the optimiser is AdamW on the shared one-cycle schedule."""

from __future__ import annotations

import lightning as L
import torch
from torch import nn

from models.schedules import one_cycle


class MultiOutputModule(L.LightningModule):
    outputs: tuple = ()  # the net's output names, in its forward's order
    predict_chunk: int = 8  # inputs per forward pass at prediction

    def losses(self, batch) -> dict:  # the subclass's: {"loss": ..., other logged parts}
        raise NotImplementedError

    def training_step(self, batch, batch_idx):
        parts = self.losses(batch)
        self.log_dict({f"train/{k}": v for k, v in parts.items()}, on_epoch=True, on_step=False, batch_size=len(batch[0]))
        return parts["loss"]

    def inference_module(self) -> nn.Module:
        return self.net.eval()

    def predict_outputs(self, x: torch.Tensor) -> dict:
        net = self.inference_module()
        outs = [[] for _ in self.outputs]
        with torch.no_grad():
            for chunk in x.split(self.predict_chunk):
                for k, o in enumerate(net(chunk)):
                    outs[k].append(o)
        return {name: torch.cat(o).numpy() for name, o in zip(self.outputs, outs)}

    def configure_optimizers(self):
        opt = torch.optim.AdamW(self.parameters(), lr=self.hparams.lr, weight_decay=self.hparams.weight_decay)
        return one_cycle(opt, self.hparams.lr, self.trainer)
