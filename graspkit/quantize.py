"""ONNX Runtime static INT8 quantization of the nets (`export.quantize=int8`, `evaluate_variants=[int8]`).

Static: activation ranges are calibrated once on training inputs (a seeded sample of
`CALIBRATION_SIZE`, encoded by the datamodule as for prediction), so inference runs integer
kernels without measuring ranges per request. The settings follow ONNX Runtime's guidance for
x86 CPUs without VNNI (what the CI machines and the 2-core benchmark have): QDQ format, uint8
activations, int8 weights per output channel, weights at 7 bits (`reduce_range`) against
saturation, MinMax calibration. The output head stays fp32: the probability and map layers
(Softmax, Sigmoid, Tanh, whatever follows them, the nodes that write the graph's outputs, and
the weighted layers that feed them: the classifier or map head) are not quantized, so scores
are not clipped to the range seen on the calibration inputs; nor are elementwise, pooling and
shape ops (QUANTIZED_OPS).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from graspkit.errors import GraspkitError

CALIBRATION_SIZE = 64  # training inputs the activation ranges are measured on
CALIBRATION_BATCH = 8
MODES = ("int8",)
SETTINGS = {"format": "QDQ", "activations": "uint8", "weights": "int8 per channel, 7 bit", "calibration": "MinMax"}


def check_mode(mode) -> str | None:
    """None (fp32) or 'int8'; anything else is a one-line error."""
    if mode is None or mode is False or str(mode).lower() in ("none", "null", "fp32", "false"):
        return None
    if str(mode) not in MODES:
        raise GraspkitError(f"export.quantize must be null, fp32 or {' or '.join(MODES)}, not {mode!r}")
    return str(mode)


def calibration_sample(inputs, seed: int = 0, n: int = CALIBRATION_SIZE) -> list:
    """A seeded sample of up to `n` of the training inputs, in their order."""
    inputs = list(inputs)
    if len(inputs) <= n:
        return inputs
    keep = np.sort(np.random.default_rng(seed).choice(len(inputs), n, replace=False))
    return [inputs[i] for i in keep]


class _Reader:
    """onnxruntime's CalibrationDataReader protocol over an encoded array, in small batches."""

    def __init__(self, name: str, data: np.ndarray):
        self.batches = iter([{name: data[i:i + CALIBRATION_BATCH]} for i in range(0, len(data), CALIBRATION_BATCH)])

    def get_next(self):
        return next(self.batches, None)


OUTPUT_OPS = ("Softmax", "LogSoftmax", "Sigmoid", "Tanh")


WEIGHTED_OPS = ("Conv", "ConvTranspose", "Gemm", "MatMul")
# Quantized: the weighted layers and the activations ORT fuses into them (their clipped ranges
# calibrate better than the raw pre-activations). Elementwise, pooling and shape ops stay fp32:
# quantized, they wreck the scratch crop CNN's oriented-gradient front end (docs/experiments/quantization.md).
QUANTIZED_OPS = WEIGHTED_OPS + ("Clip", "Relu")


def _output_nodes(graph) -> list[str]:
    """Names of the nodes kept in fp32: the OUTPUT_OPS, everything downstream of them, the
    nodes that produce the graph's outputs, and upstream of those, each path back to (and
    including) its first weighted layer."""
    consumers, producer = {}, {}
    for node in graph.node:
        for name in node.input:
            consumers.setdefault(name, []).append(node)
        for name in node.output:
            producer[name] = node
    outputs = {o.name for o in graph.output}
    heads = [n for n in graph.node if n.op_type in OUTPUT_OPS or set(n.output) & outputs]
    seen, todo = set(), list(heads)
    while todo:  # downstream
        node = todo.pop()
        if node.name not in seen:
            seen.add(node.name)
            todo.extend(c for out in node.output for c in consumers.get(out, []))
    todo = [producer[i] for n in list(heads) for i in n.input if i in producer]
    while todo:  # upstream, to the head's weighted layers
        node = todo.pop()
        if node.name in seen and node not in heads:
            continue
        seen.add(node.name)
        if node.op_type not in WEIGHTED_OPS:
            todo.extend(producer[i] for i in node.input if i in producer)
    return sorted(seen)


def quantize_onnx(fp32_path: Path, int8_path: Path, calibration: np.ndarray) -> dict:
    """Write the static INT8 model of `fp32_path` to `int8_path`; returns the settings for model.json."""
    import logging

    import onnx

    calibration = np.ascontiguousarray(np.asarray(calibration))
    if not len(calibration):
        raise GraspkitError("INT8 quantization needs calibration inputs; the training set is empty")
    name = onnx.load(str(fp32_path), load_external_data=False).graph.input[0].name
    root = logging.getLogger()
    level = root.level
    root.setLevel(max(level, logging.ERROR))  # the quantizer reports each bias copy at INFO
    try:
        return _quantize(fp32_path, int8_path, calibration, name)
    finally:
        root.setLevel(level)


def _quantize(fp32_path: Path, int8_path: Path, calibration: np.ndarray, name: str) -> dict:
    import onnx
    from onnxruntime.quantization import CalibrationMethod, QuantFormat, QuantType, quantize_static
    from onnxruntime.quantization.shape_inference import quant_pre_process

    with tempfile.TemporaryDirectory(prefix="graspkit-int8-") as tmp:
        prepared = Path(tmp) / "prepared.onnx"
        try:
            quant_pre_process(str(fp32_path), str(prepared), skip_symbolic_shape=True)
        except Exception:  # shape inference or graph optimisation refused: quantize the graph as exported
            prepared = Path(fp32_path)
        fp32_nodes = _output_nodes(onnx.load(str(prepared)).graph)
        quantize_static(str(prepared), str(int8_path), _Reader(name, calibration), quant_format=QuantFormat.QDQ,
                        nodes_to_exclude=fp32_nodes, op_types_to_quantize=list(QUANTIZED_OPS),
                        per_channel=True, reduce_range=True, activation_type=QuantType.QUInt8,
                        weight_type=QuantType.QInt8, calibrate_method=CalibrationMethod.MinMax,
                        calibration_providers=["CPUExecutionProvider"])
    return {"mode": "int8", **SETTINGS, "calibration_inputs": int(len(calibration)), "fp32_nodes": len(fp32_nodes)}


class OnnxModule:
    """An ONNX Runtime session called like the torch inference module it was exported from
    (a tensor in; a tensor, or a tuple of them, out), so a fitted estimator's predictions
    can run through its INT8 model unchanged."""

    def __init__(self, path: Path):
        import onnxruntime as ort

        from graspkit.onnx_io import session_options

        self.session = ort.InferenceSession(str(path), session_options(), providers=["CPUExecutionProvider"])
        self.input = self.session.get_inputs()[0].name

    def eval(self):
        return self

    def __call__(self, x):
        import torch

        outs = [torch.from_numpy(o) for o in self.session.run(None, {self.input: x.detach().cpu().numpy()})]
        return outs[0] if len(outs) == 1 else tuple(outs)


def int8_module(module, calibration: np.ndarray, workdir: Path) -> OnnxModule:
    """`module` (a torch inference module) exported to ONNX and quantized in `workdir`."""
    import torch

    from graspkit.onnx_io import save_onnx

    calibration = np.asarray(calibration)
    example = torch.from_numpy(calibration[:2])
    with torch.no_grad():
        out = module(example)
    outputs = [f"output_{i}" for i in range(len(out))] if isinstance(out, (tuple, list)) else ["output_0"]
    workdir = Path(workdir)
    save_onnx(module, example, workdir, "input", outputs, {n: {0: "batch"} for n in ["input", *outputs]})
    quantize_onnx(workdir / "model.onnx", workdir / "model.int8.onnx", calibration)
    return OnnxModule(workdir / "model.int8.onnx")
