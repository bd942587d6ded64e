"""User-facing errors: one line on stderr and exit code 2, never a traceback.

Every CLI (train.py, predict.py, export.py) funnels failures through `run_cli`, so a
missing file, a corrupt export or a bad override reads the same way everywhere.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Callable, NoReturn

from perception.errors import GraspkitError

__all__ = ["GraspkitError", "OneLineArgumentParser", "fail", "one_line", "run_cli"]

EXIT_USER_ERROR = 2


def one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return text or exc.__class__.__name__


def fail(message: str) -> NoReturn:
    sys.stderr.write(f"error: {' '.join(message.split())}\n")
    sys.stderr.flush()
    raise SystemExit(EXIT_USER_ERROR)


def run_cli(main: Callable[[], object]) -> object:
    """Run `main`; turn expected failures into `error: ...` + exit 2."""
    try:
        return main()
    except GraspkitError as exc:
        fail(one_line(exc))
    except KeyboardInterrupt:
        fail("interrupted")
    except Exception as exc:  # config composition, OmegaConf and I/O errors from libraries
        if os.environ.get("GRASPKIT_DEBUG"):  # developers: GRASPKIT_DEBUG=1 shows the traceback
            raise
        cause = _user_cause(exc)
        if cause is not None:  # e.g. Hydra's InstantiationException around a constructor's check
            fail(one_line(cause))
        name = exc.__class__.__name__
        fail(f"{name}: {one_line(exc)}")


def _user_cause(exc: BaseException) -> GraspkitError | None:
    """The GraspkitError a library wrapped (raise ... from), if any."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, GraspkitError):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__
    return None


class OneLineArgumentParser(argparse.ArgumentParser):
    """argparse whose usage errors read like every other bad input: one line, exit 2."""

    def error(self, message):
        fail(message)
