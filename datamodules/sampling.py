"""Training-set shuffling that depends only on (seed, epoch), so a run resumed from a
checkpoint sees the same batches as one that was never stopped."""

from __future__ import annotations

import torch
from torch.utils.data import DataLoader, Sampler


class EpochShuffleSampler(Sampler[int]):
    """Epoch e's order is the one a `RandomSampler(generator=torch.Generator().manual_seed(seed))`
    inside a `DataLoader(generator=...)` gives on its e-th pass (per pass: one int64 draw for the
    loader's base seed, the permutation, and the empty remainder's permutation), replayed from the seed instead of carried in a
    generator's state. Lightning calls `set_epoch` before every epoch, also after a resume."""

    def __init__(self, n: int, seed: int):
        self.n, self.seed, self.epoch = int(n), int(seed), 0

    def set_epoch(self, epoch: int) -> None:
        self.epoch = int(epoch)

    def __len__(self) -> int:
        return self.n

    def __iter__(self):
        g = torch.Generator().manual_seed(self.seed)
        for _ in range(self.epoch):
            torch.empty((), dtype=torch.int64).random_(generator=g)
            torch.randperm(self.n, generator=g)
            torch.randperm(self.n, generator=g)
        torch.empty((), dtype=torch.int64).random_(generator=g)
        yield from torch.randperm(self.n, generator=g).tolist()


def shuffled_loader(dataset, batch_size: int, seed: int, num_workers: int = 0, drop_last: bool = False,
                    collate_fn=None) -> DataLoader:
    """The training loader every datamodule uses. Its own generator (worker base seeds) keeps
    the global RNG, which dropout and augmentation draw from, untouched by data loading."""
    return DataLoader(dataset, batch_size=batch_size, sampler=EpochShuffleSampler(len(dataset), seed),
                      generator=torch.Generator().manual_seed(seed), num_workers=num_workers, drop_last=drop_last,
                      collate_fn=collate_fn)
