"""Disk caches built on first use, safe when several processes ask at once.

A cache entry is built by one process under a file lock (`filelock`), written to a name of
that process's own and renamed into place, so a reader never sees half a file and two
processes (test workers, sweep jobs, `make setup` beside a test run) never build it twice.
"""

from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path
from typing import Callable

from filelock import FileLock, Timeout


def lock_path(path: Path) -> Path:
    return Path(path).with_name(Path(path).name + ".lock")


@contextmanager
def cache_lock(path: Path, blocking: bool = True):
    """Hold the build lock of cache entry `path`; with blocking=False, raise filelock.Timeout
    at once if another process holds it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with FileLock(str(lock_path(path)), timeout=-1 if blocking else 0):
        yield


@contextmanager
def atomic_path(path: Path):
    """A temporary name beside `path` (same suffix, so writers that add one keep it) that
    becomes `path` when the block ends without an error, and is removed otherwise."""
    path = Path(path)
    tmp = path.with_name(f"{path.stem}.{os.getpid()}.partial{path.suffix}")
    tmp.unlink(missing_ok=True)
    try:
        yield tmp
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def cached_file(path: Path, write: Callable[[Path], None], blocking: bool = True) -> Path | None:
    """`path`, built first by `write(tmp)` if missing. Only one process builds it; the others
    wait for that build (blocking) or get None at once (blocking=False: come back later)."""
    path = Path(path)
    if path.is_file():
        return path
    try:
        with cache_lock(path, blocking=blocking):
            if not path.is_file():  # built by another process while we waited
                with atomic_path(path) as tmp:
                    write(tmp)
    except Timeout:
        return None
    return path
