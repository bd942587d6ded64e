"""ONNX files: writing a torch module's graph and opening one with ONNX Runtime (the leaf that
graspkit.export and graspkit.quantize both use)."""

from __future__ import annotations

import os
import warnings
from pathlib import Path

from graspkit.errors import GraspkitError

ONNX_FILE = "model.onnx"


def save_onnx(module, example: "torch.Tensor", folder: Path, input_name: str, output_name: str | list[str],
              dynamic_axes: dict[str, dict[int, str]]) -> str:
    import torch

    module = module.eval()
    path = folder / ONNX_FILE
    with torch.no_grad(), warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        torch.onnx.export(
            module, (example,), str(path), input_names=[input_name],
            output_names=[output_name] if isinstance(output_name, str) else list(output_name),
            dynamic_axes=dynamic_axes, opset_version=17,
            # The TorchScript exporter: exact dynamic batch axis, no onnxscript graph rewrite.
            dynamo=False,
        )
    return ONNX_FILE


def session_options():
    """ONNX Runtime session options for graspkit's sessions: OMP_NUM_THREADS intra-op threads
    (ONNX Runtime's own pool ignores it; default one per core), and threads that sleep between
    runs unless GRASPKIT_ORT_SPIN=1. A spinning pool holds its cores after each run, against the
    numpy stages and the server's HTTP process (a scene request on 2 threads: serving.md)."""
    import onnxruntime as ort

    options = ort.SessionOptions()
    options.log_severity_level = 3
    threads = os.environ.get("OMP_NUM_THREADS", "")
    if threads.isdigit() and int(threads) > 0:
        options.intra_op_num_threads = int(threads)
    spin = os.environ.get("GRASPKIT_ORT_SPIN", "0")
    if spin not in ("0", "1"):
        raise GraspkitError(f"GRASPKIT_ORT_SPIN must be 0 or 1, not {spin!r}")
    options.add_session_config_entry("session.intra_op.allow_spinning", spin)
    return options


def onnx_session(folder: Path, artifact: str):
    import onnxruntime as ort

    path = Path(folder) / artifact
    if not path.is_file():
        raise GraspkitError(f"export is missing {artifact}")
    options = session_options()
    try:
        return ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])
    except Exception as exc:
        raise GraspkitError(f"{path} is not a valid ONNX model ({' '.join(str(exc).split())[:160]})") from None
