"""C libraries that print: PyBullet writes its build time on import and its argv on connect
(stderr), V-HACD its progress (stdout), from C, past Python's sys.stdout."""

from __future__ import annotations

import os
from contextlib import contextmanager


@contextmanager
def quiet_c_output():
    """PyBullet prints from C: V-HACD's progress (stdout), its build time on import and its
    argv on connect (stderr). Keep them out of the user's output."""
    import sys

    sys.stdout.flush()
    sys.stderr.flush()
    saved = {fd: os.dup(fd) for fd in (1, 2)}
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in saved:
            os.dup2(devnull, fd)
        yield
    finally:
        flush_c_stdout()  # C's stdio buffers what it prints: flush it while it still goes to devnull
        for fd, copy in saved.items():
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)


def flush_c_stdout() -> None:
    import ctypes

    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # no C library to flush: nothing was buffered by it
        pass


