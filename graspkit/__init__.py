"""graspkit: the task layer (task registry, protocol runner, training, export I/O) over
perception/, datamodules/, models/ and evaluation/.

Importing the package loads nothing heavy: predict.py and `graspkit.load_export` stay light.
The config resolvers live in `graspkit.config` (imported by train.py and export.py).
"""

from graspkit.root import REPO_ROOT  # noqa: F401


def load_export(path):
    """The task predictor of an export folder; see graspkit.api."""
    from graspkit.api import load_export as _load

    return _load(path)
