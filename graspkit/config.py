"""OmegaConf resolvers the configs use; import this module before composing conf/."""

from omegaconf import OmegaConf

from graspkit.root import REPO_ROOT

# ${graspkit_root:} in conf/paths: the repository, wherever it was cloned.
if not OmegaConf.has_resolver("graspkit_root"):
    OmegaConf.register_new_resolver("graspkit_root", lambda: str(REPO_ROOT))
if not OmegaConf.has_resolver("eval_views"):
    # views for a sweep at 30 degrees apart: 90 -> 4, 180 -> 7
    OmegaConf.register_new_resolver("eval_views", lambda sweep: int(round(float(sweep) / 30.0)) + 1)
if not OmegaConf.has_resolver("rows_for_cols"):
    # the paper's 4:3 grid (64 x 48): sweeping grid_cols keeps the aspect
    OmegaConf.register_new_resolver("rows_for_cols", lambda cols: int(round(int(cols) * 3 / 4)))
if not OmegaConf.has_resolver("graspkit_help"):
    # `python train.py --help`: tasks, models, data and experiments from the registry
    def _help() -> str:
        from graspkit.registry import help_text

        return help_text()

    OmegaConf.register_new_resolver("graspkit_help", _help)
