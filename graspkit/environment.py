"""The environment a run ran in: the lock it was installed from and the versions that decide
its figures. Each run writes it (environment.json beside metrics.json); the README's tables
name it in their captions, and docs/environment.md keeps one line per published table."""

from __future__ import annotations

import functools
import hashlib
import platform
import time
from importlib import metadata

from graspkit.root import REPO_ROOT

LOCK = REPO_ROOT / "requirements.lock"
# the packages whose releases can move a figure: what a reader checks first
KEY_PACKAGES = ("torch", "numpy", "open3d", "opencv-python-headless", "scikit-learn", "scikit-image", "scipy",
                "onnxruntime", "lightning", "timm")


def lock_digest() -> str | None:
    """The first 12 hex digits of requirements.lock's SHA-256 (None without a lock)."""
    return hashlib.sha256(LOCK.read_bytes()).hexdigest()[:12] if LOCK.is_file() else None


def installed(name: str) -> str | None:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def lock_pins() -> dict[str, str]:
    """Package -> version, as requirements.lock pins them."""
    if not LOCK.is_file():
        return {}
    pins = {}
    for line in LOCK.read_text().splitlines():
        if "==" in line and not line.startswith((" ", "#")):
            name, version = line.split(" ", 1)[0].split("==")
            pins[name.lower()] = version
    return pins


def environment() -> dict:
    """This process's environment: the lock's digest, whether every key package is the locked
    version, the key versions, Python and platform."""
    versions = {name: installed(name) for name in KEY_PACKAGES}
    pins = lock_pins()
    on_lock = bool(pins) and all(v is None or pins.get(n) == v for n, v in versions.items())
    return {"lock": lock_digest(), "on_lock": on_lock, "versions": versions,
            "python": platform.python_version(), "platform": platform.platform(terse=True)}


def describe(env: dict | None) -> str:
    """One caption line: 'requirements.lock 1a2b3c4d5e6f (torch 2.14.1, numpy 2.4.6, ...)'."""
    if not env:
        return "before the lock (versions not recorded)"
    v = env.get("versions", {})
    short = ", ".join(f"{n.replace('opencv-python-headless', 'opencv')} {v[n]}"
                      for n in ("torch", "numpy", "open3d", "opencv-python-headless", "scikit-learn") if v.get(n))
    where = f"requirements.lock {env['lock']}" if env.get("lock") and env.get("on_lock") else "packages off the lock"
    return f"{where} ({short})"


@functools.lru_cache(maxsize=None)
def matmul_gflops(n: int = 2048, threads: int = 2, repeats: int = 5) -> float:
    """The machine's reference figure: a 2048² fp32 matmul on 2 threads, GFLOP/s (best of 5).
    Machines of one kind differ 2-3x in speed; a timing is comparable only beside this."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(threads)
    try:
        a, b = torch.randn(n, n), torch.randn(n, n)
        a @ b
        best = min(_seconds(lambda: a @ b) for _ in range(repeats))
    finally:
        torch.set_num_threads(before)
    return 2 * n**3 / best / 1e9


def _seconds(fn) -> float:
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def reference_line() -> str:
    return f"reference: 2048² fp32 matmul on 2 threads, {matmul_gflops():.0f} GFLOP/s"
