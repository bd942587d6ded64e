"""Text task speed figures (printed, not asserted):
full CV wall time per model, CNN training samples/s, predict latency per query (eager and exported).

    python benchmarks/text_benchmark.py [--repeats 1] [--models text_nb,text_bm25,text_svm,text_svm_glove,text_cnn]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from common import ROOT, per_call_ms  # noqa: E402  (puts the repository on sys.path)

import torch  # noqa: E402
from hydra import compose, initialize_config_dir  # noqa: E402
from omegaconf import open_dict  # noqa: E402

import graspkit.config  # noqa: E402,F401  (registers the config resolvers)
from graspkit.training import train  # noqa: E402

QUERY = "a writing instrument with a metal nib that draws ink from a reservoir"


def cfg_for(model: str, out: Path, repeats: int, *extra: str):
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=[f"model={model}", f"task.protocol.n_repeats={repeats}", "logger=none", *extra])
    with open_dict(cfg):
        cfg.paths.output_dir = str(out)
    return cfg


def latency(fn, n=50) -> float:
    return per_call_ms(fn, n=n, warmup=1)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--models", default="text_nb,text_bm25,text_svm,text_svm_glove,text_cnn")
    args = ap.parse_args()
    print(f"torch threads: {torch.get_num_threads()}")
    print(f"{'model':<16}{'CV wall s':>10}{'acc_lenient':>13}{'predict ms (exported)':>23}")
    from graspkit.tasks.text.predictor import TextPredictor

    with tempfile.TemporaryDirectory() as tmp:
        for model in args.models.split(","):
            out = Path(tmp) / model
            t = time.perf_counter()
            acc = train(cfg_for(model, out, args.repeats))
            wall = time.perf_counter() - t
            predictor = TextPredictor(out / "export")
            ms = latency(lambda: predictor.predict(QUERY))
            print(f"{model:<16}{wall:>10.1f}{acc:>13.3f}{ms:>23.2f}")

        # CNN training throughput and eager vs ONNX latency on one fitted model.
        from datamodules.text import TextGraspDataModule
        from models.text_cnn import TextCNNModule

        dm = TextGraspDataModule(ROOT / "data/text_grasps/objectDescriptionsDataset", ROOT / "data/text_grasps/objectLabelingDataset.csv")
        dm.setup()
        dm.set_fold(dm.texts, dm.labels)
        module = TextCNNModule(**dm.model_kwargs())
        opt = module.configure_optimizers()
        loader = dm.train_dataloader()
        module.train()
        n, t = 0, time.perf_counter()
        for _ in range(5):
            for batch in loader:  # (token ids, labels, per-class target scores)
                opt.zero_grad()
                loss, _ = module._loss(batch)
                loss.backward()
                opt.step()
                n += len(batch[1])
        print(f"text_cnn training: {n / (time.perf_counter() - t):.0f} samples/s (batch {dm.batch_size}, max_len {dm.max_len})")
        ids = dm.encode([QUERY])
        eager = latency(lambda: module.predict_scores(ids))
        from graspkit import export as ex

        folder = Path(tmp) / "onnx"
        folder.mkdir()
        art = ex.save_onnx(module.inference_module(), ids, folder, "token_ids", "scores", {"token_ids": {0: "batch"}})
        session = ex.onnx_session(folder, art)
        onnx_ms = latency(lambda: session.run(None, {"token_ids": ids.numpy()}))
        print(f"text_cnn forward per query: eager {eager:.2f} ms, onnxruntime {onnx_ms:.2f} ms (tokenisation excluded)")


if __name__ == "__main__":
    main()
