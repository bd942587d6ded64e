"""Wall time per named stage of one call, for the profiles in the benchmarks:

    t = Stages()
    with t("plane fit"):
        ...
    t.ms  # {"plane fit": 12.3}
"""

from __future__ import annotations

import time
from contextlib import contextmanager


class Stages:
    def __init__(self):
        self.ms: dict[str, float] = {}

    @contextmanager
    def __call__(self, name: str):
        started = time.perf_counter()
        try:
            yield
        finally:
            self.ms[name] = self.ms.get(name, 0.0) + 1000 * (time.perf_counter() - started)
