"""Which ops to quantize: the table in docs/experiments/quantization.md ("How the quantized set
was chosen"). An export's fp32 ONNX model is quantized with each candidate setting, calibrated on
64 TrashNet photos and compared with fp32 on the others (mean |Δp|, argmax agreement).

    python scripts/quantization_choice.py [EXPORT]   (default: the serving benchmark's crop CNN,
                                                      logs/benchmarks/exports/scene/export)
"""

import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def main(export: Path) -> None:
    import onnx
    import onnxruntime as ort
    from onnxruntime.quantization import CalibrationMethod, QuantFormat, QuantType, quantize_static
    from onnxruntime.quantization.shape_inference import quant_pre_process

    from datamodules.preprocessing import encode_rgb
    from graspkit.quantize import QUANTIZED_OPS, WEIGHTED_OPS, _output_nodes, _Reader
    from perception.image_io import read_rgb

    files = sorted((ROOT / "data" / "trashnet_subset").glob("*/*.jpg"))
    files = files[:: max(1, len(files) // 120)]
    np.random.default_rng(0).shuffle(files)
    x = encode_rgb([read_rgb(f) for f in files], 224, True)
    source = export / "model.onnx"
    if not source.is_file():
        sys.exit(f"error: {source} not found (python benchmarks/serving_benchmark.py makes it)")
    name = ort.InferenceSession(str(source), providers=["CPUExecutionProvider"]).get_inputs()[0].name
    ref = ort.InferenceSession(str(source), providers=["CPUExecutionProvider"]).run(None, {name: x[64:]})[0]
    with tempfile.TemporaryDirectory() as tmp:
        prepared, out = Path(tmp) / "prepared.onnx", Path(tmp) / "int8.onnx"
        quant_pre_process(str(source), str(prepared), skip_symbolic_shape=True)
        graph = onnx.load(str(prepared)).graph
        head = _output_nodes(graph)
        depthwise = [n.name for n in graph.node if n.op_type == "Conv" and any(a.name == "group" and a.i > 1 for a in n.attribute)]
        rows = [("every op ONNX Runtime quantizes", None, [], True, CalibrationMethod.MinMax),
                ("weighted layers only", list(WEIGHTED_OPS), [], True, CalibrationMethod.MinMax),
                ("weighted layers, ReLU and ReLU6 (the default)", list(QUANTIZED_OPS), [], True, CalibrationMethod.MinMax),
                ("the same, weights at 8 bits (`reduce_range` off)", list(QUANTIZED_OPS), [], False, CalibrationMethod.MinMax),
                ("the same, depthwise convolutions left fp32", list(QUANTIZED_OPS), depthwise, True, CalibrationMethod.MinMax),
                ("the same, Percentile calibration", list(QUANTIZED_OPS), [], True, CalibrationMethod.Percentile)]
        print(f"{len(files)} photos, {len(x) - 64} compared; {source}\n")
        print("| quantized ops | mean \\|Δp\\| | agreement |\n|---|---|---|")
        for label, ops, exclude, reduce_range, method in rows:
            quantize_static(str(prepared), str(out), _Reader(name, x[:64]), quant_format=QuantFormat.QDQ, per_channel=True,
                            reduce_range=reduce_range, activation_type=QuantType.QUInt8, weight_type=QuantType.QInt8,
                            op_types_to_quantize=ops, nodes_to_exclude=head + exclude, calibrate_method=method)
            p = ort.InferenceSession(str(out), providers=["CPUExecutionProvider"]).run(None, {name: x[64:]})[0]
            print(f"| {label} | {np.abs(p - ref).mean():.3f} | {(p.argmax(1) == ref.argmax(1)).mean():.3f} |", flush=True)


if __name__ == "__main__":
    import logging

    logging.getLogger().setLevel(logging.ERROR)
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "logs" / "benchmarks" / "exports" / "scene" / "export")
