"""The Python API for inference: `graspkit.load_export(path)` returns the export's task
predictor (graspkit.contracts.Predictor). It imports only what that export needs: no
Lightning, Hydra or training code; torch only where the model needs it.

    import graspkit
    p = graspkit.load_export("logs/text/runs/.../export")
    p.predict_input("text", "a small hand tool with a blade")   # dict, as predict.py --json prints
    p.predict_batch("object", ["stapler", "sponge"])            # a list of them
"""

from __future__ import annotations

from pathlib import Path


def load_export(path: str | Path):
    """The predictor for the export folder `path` (model.json names its task)."""
    from graspkit import registry
    from graspkit.export import read_meta

    meta = read_meta(Path(path))
    return registry.get(meta["task"]).load_predictor(path)
