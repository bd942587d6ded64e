"""graspkit: shared plumbing (errors, paths, export I/O, Hydra callbacks, task runners)."""

from pathlib import Path

from omegaconf import OmegaConf

REPO_ROOT = Path(__file__).resolve().parent.parent

# ${graspkit_root:} in conf/paths: the repository, wherever it was cloned.
if not OmegaConf.has_resolver("graspkit_root"):
    OmegaConf.register_new_resolver("graspkit_root", lambda: str(REPO_ROOT))
