"""Scene parsing for grasping: the object classifier's protocol (balanced 70/30 random
splits, repeated), metrics, artifacts and export. Segmentation, region properties and grasp
poses are the classical core in perception/; they run at prediction time on whole scenes
(predict.py) with the segmentation settings stored in the export."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from evaluation.classification import confusion, mean_std, per_class_precision_recall, plot_confusion
from graspkit.model_factory import ModelSpec
from graspkit.protocol_runner import ProtocolPredictions, class_predictions, classify, run_protocol
from graspkit.report import Column, job_metric, results_table, show

TASK = "scene"


# The README's table (scripts/readme_results.py): one row per model and dataset
README_COLUMNS = [Column("eval/acc", "accuracy, held-out 30 %")]


def _plain(d) -> dict:
    return OmegaConf.to_container(d, resolve=True) if isinstance(d, DictConfig) else dict(d or {})


class SceneTask:
    name = TASK

    def __init__(self, segmentation: dict | None = None, open_set: dict | None = None, clutter: dict | None = None,
                 gripper: dict | None = None):
        """`open_set`: `accept_known` (the share of held-out known crops the rejection threshold
        accepts; null = no rejection) and `unknown` (a folder of images of other classes, or
        null: then open-set accuracy is not measured). `clutter`: the segmentation benchmark on
        rendered cluttered tables (`scenes` > 0 runs it) and the real table captures. `gripper`:
        finger sizes in pixels for the grasps' collision flags (stored in the export)."""
        self.segmentation = _plain(segmentation)
        self.open_set = _plain(open_set)
        self.clutter = _plain(clutter)
        self.gripper = _plain(gripper)
        self.reject_threshold_ = None
        self._check()

    def _check(self) -> None:
        """Config mistakes fail before any training, with the key's name."""
        from graspkit.errors import GraspkitError

        accept = self.open_set.get("accept_known")
        if accept is not None and not (isinstance(accept, (int, float)) and 0 < accept <= 1):
            raise GraspkitError(f"task.runner.open_set.accept_known must be in (0, 1] or null, not {accept!r}")
        unknown = self.open_set.get("unknown")
        if unknown and not Path(unknown).is_dir():
            raise GraspkitError(f"task.runner.open_set.unknown: image folder not found: {unknown}")
        scenes = self.clutter.get("scenes", 0)
        if not isinstance(scenes, int) or scenes < 0:
            raise GraspkitError(f"task.runner.clutter.scenes must be a whole number >= 0, not {scenes!r}")
        if scenes and self.clutter.get("meshes", "test") not in ("train", "test"):
            raise GraspkitError(f"task.runner.clutter.meshes must be train or test, not {self.clutter.get('meshes')!r}")
        held = self.clutter.get("heldout_scenes", 0) or 0
        if not isinstance(held, int) or held < 0:
            raise GraspkitError(f"task.runner.clutter.heldout_scenes must be a whole number >= 0, not {held!r}")
        if scenes and held:
            from graspkit.tasks.scene.clutter import heldout_config

            heldout_config(self.clutter)  # a mistyped setting fails before any training

    def uses_learned(self) -> bool:
        """Whether this run's segmentation variant, or its clutter benchmark, is the learned segmenter."""
        benchmark = int(self.clutter.get("scenes", 0) or 0) > 0 and "learned" in (self.clutter.get("segmenters") or [])
        return self.segmentation.get("variant") == "learned" or benchmark

    def _unknown_images(self):
        root = self.open_set.get("unknown")
        if not root:
            return None
        from datamodules.image_folders import load_image_folders

        classes = self.open_set.get("unknown_classes")
        return load_image_folders(root, list(classes) if classes else None, int(self.open_set.get("max_side", 256)),
                                  min_classes=1).images

    def cross_validate(self, model: ModelSpec, dm, protocol) -> ProtocolPredictions:
        unknown = self._unknown_images()

        def predict(est, X):  # held-out known crops, and with an unknown set its images too
            out = classify(est, X)
            if unknown is not None:
                out["unknown_proba"] = est.predict_proba(unknown)
            return out

        results = run_protocol(model.make, dm.inputs, dm.labels, protocol, desc=f"{model.name} on {dm.name}",
                               predict_split=predict, state=model.protocol_state())
        return class_predictions(results, protocol.n_repeats, len(dm.labels), len(dm.label_names))

    def _open_set_metrics(self, result: ProtocolPredictions, dm, out: Path) -> dict:
        """The rejection threshold per split from that split's held-out known crops (their
        median goes into the export); with an unknown set, open-set accuracy per split: the
        threshold calibrated on one half of the held-out known crops, scored on the other half
        and on every unknown image."""
        from evaluation import open_set as osr

        accept = float(self.open_set["accept_known"])
        thresholds, rows = [], []
        for r in result.splits or []:
            test, outputs = r.split.test, r.outputs
            proba = np.zeros((len(test), len(dm.label_names)))
            proba[:, np.asarray(outputs["classes"])] = outputs["proba"]
            thresholds.append(osr.calibrate(proba, accept))
            if "unknown_proba" in outputs:
                unknown = np.zeros((len(outputs["unknown_proba"]), len(dm.label_names)))
                unknown[:, np.asarray(outputs["classes"])] = outputs["unknown_proba"]
                cal, ev = osr.calibration_halves(dm.labels[test], seed=len(rows))
                t = osr.calibrate(proba[cal], accept)
                rows.append(osr.open_set_scores(proba[ev], dm.labels[test][ev], unknown, t))
        if not thresholds:
            return {}
        self.reject_threshold_ = float(np.median(thresholds))
        metrics = {"eval/reject_threshold": self.reject_threshold_}
        if rows:
            for key in rows[0]:
                metrics[f"eval/open_set_{key}" if not key.startswith("open_set") else f"eval/{key}"] = \
                    float(np.mean([row[key] for row in rows]))
            with open(out / "open_set.csv", "w", newline="") as fh:
                writer = csv.DictWriter(fh, fieldnames=["split", *rows[0]])
                writer.writeheader()
                writer.writerows({"split": i, **row} for i, row in enumerate(rows))
        return metrics

    def evaluate(self, result: ProtocolPredictions, dm, out: Path, model_name: str) -> dict:
        preds = result.predictions
        tested = preds >= 0
        correct = (preds == dm.labels[None, :]) & tested
        per_repeat = correct.sum(axis=1) / np.clip(tested.sum(axis=1), 1, None)
        metrics = {"eval/repeats": int(preds.shape[0]), "eval/test_images_per_repeat": int(tested[0].sum())}
        metrics["eval/acc_mean"], metrics["eval/acc_std"] = mean_std(per_repeat)
        for r, acc in enumerate(per_repeat):
            metrics[f"eval/acc_repeat{r}"] = float(acc)
        matrix = confusion(dm.labels, preds, len(dm.label_names))
        precision, recall = per_class_precision_recall(matrix)
        for name, p, r in zip(dm.label_names, precision, recall):
            metrics[f"eval/precision_{name}"], metrics[f"eval/recall_{name}"] = float(p), float(r)
        # Balanced accuracy over classes = the mean of the diagonal of the paper's Figure 4.
        metrics["eval/mean_class_recall"] = float(recall.mean())
        with open(out / "per_image.csv", "w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(["image", "label", "times_tested", "times_right"])
            for i, path in enumerate(dm.dataset.paths):
                writer.writerow([str(Path(path).relative_to(dm.dataset.root)), dm.label_names[dm.labels[i]],
                                 int(tested[:, i].sum()), int(correct[:, i].sum())])
        np.save(out / "test_predictions.npy", preds)
        if self.open_set.get("accept_known") is not None:
            metrics.update(self._open_set_metrics(result, dm, out))
        if int(self.clutter.get("scenes", 0) or 0) > 0:
            from graspkit.tasks.scene.clutter import evaluate_clutter, write_table

            metrics.update(evaluate_clutter(self.clutter, self.segmentation, out))
            write_table(metrics, out / "clutter.md")
        plot_confusion(matrix, dm.label_names, out / "confusion_matrix.png",
                       f"{model_name} on {dm.name}: {preds.shape[0]} random 70/30 splits")
        return metrics

    # ------------------------------------------------------------------ export (graspkit.training.fit_and_export)
    export_io = ("images", "probabilities")  # the ONNX graph's input and output names

    def final_data(self, dm, cfg: DictConfig):
        """One class-balanced training set of all images (the paper's rule)."""
        rng = np.random.default_rng(int(cfg.seed))
        per_class = np.bincount(dm.labels).min()
        index = np.sort(np.concatenate([rng.permutation(np.flatnonzero(dm.labels == c))[:per_class]
                                        for c in range(len(dm.label_names))]))
        return dm.inputs[index], dm.labels[index]

    def export_metadata(self, dm, cfg: DictConfig) -> dict:
        """The classifier's labels with the segmentation, gripper and open-set settings predict applies."""
        return {
            "label_names": dm.label_names,
            "segmentation": self._stored_segmentation(),
            "gripper": self.gripper,
            # below this confidence a crop is 'unknown' (calibrated on held-out known crops)
            "reject": None if self.reject_threshold_ is None else {
                "score": "max_probability", "threshold": self.reject_threshold_,
                "accept_known": float(self.open_set["accept_known"])},
            "data": {"name": dm.name, "root": str(Path(dm.root).name),
                     "images": int(np.bincount(dm.labels).min() * len(dm.label_names))},
        }

    def fitted_metadata(self, est, dm, X, folder: Path) -> dict:
        if not self.uses_learned():
            return {}
        # the export carries its segmenter, so predict needs nothing else
        import shutil

        from graspkit.tasks.scene.segmenter import trained_segmenter

        shutil.copytree(trained_segmenter(self.segmentation["learned"]), folder / "segmenter")
        stored = self._stored_segmentation()
        return {"segmentation": {**stored, "learned": {**stored["learned"], "path": "segmenter"}}}

    def _stored_segmentation(self) -> dict:
        from graspkit.tasks.scene.segmenter import without_trainer

        if "learned" not in self.segmentation:
            return self.segmentation
        return {**self.segmentation, "learned": without_trainer(self.segmentation["learned"])}

    def print_report(self, metrics: dict, model_name: str, paper: dict, out: Path) -> None:
        table = results_table(f"scene objects: {model_name} ({metrics['eval/repeats']} balanced 70/30 splits)")
        ref = paper.get("eval/acc_mean")
        table.add_row("accuracy", f"{metrics['eval/acc_mean']:.3f} ± {metrics['eval/acc_std']:.3f}",
                      "" if ref is None else f"{ref:.2f}")
        table.add_row("mean class recall", f"{metrics['eval/mean_class_recall']:.3f}", "")
        if "eval/open_set_acc" in metrics:
            table.add_row("open-set accuracy (balanced)", f"{metrics['eval/open_set_acc']:.3f} "
                          f"({metrics['eval/open_set_balanced_acc']:.3f})", "")
        from graspkit.tasks.scene.clutter import headline

        clutter = headline(metrics)
        if clutter is not None:
            table.add_row(f"clutter overlap F / IoU>=0.75 ({clutter[0]})", f"{clutter[1]:.3f} / {clutter[2]:.3f}", "")
        show(table, out)


def readme_comparisons(jobs: list[dict]) -> list[str]:
    """The README's lines under the paper table: each CNN (pretrained, from scratch) against BoVW
    per dataset, split by split."""
    lines = []
    for data in sorted({j.get("data") for j in jobs if j.get("data")}):
        b = job_metric(jobs, "bovw_svm", "eval/acc_mean", data)
        for cnn, what in (("crop_cnn", "pretrained EfficientNet-Lite0"), ("crop_cnn_scratch", "from scratch")):
            c = job_metric(jobs, cnn, "eval/acc_mean", data)
            if b is not None and c is not None:
                verdict = "beats" if c > b else "does not beat"
                line = f"- {data}: {cnn} ({what}) {c:.3f} vs bovw_svm {b:.3f}: it {verdict} BoVW ({c - b:+.3f})"
                lines.append(line + paired_splits(jobs, data, cnn) + ".")
    return lines


def paired_splits(jobs: list[dict], data: str, cnn: str = "crop_cnn") -> str:
    """Both classifiers ran on the same splits: their per-split accuracies side by side and the
    standard error of the mean paired difference, which says whether the gap is larger than the
    split-to-split noise."""
    pairs = []
    while True:
        b, c = (job_metric(jobs, m, f"eval/acc_repeat{len(pairs)}", data) for m in ("bovw_svm", cnn))
        if b is None or c is None:
            break
        pairs.append((c, b))
    if len(pairs) < 2:
        return ""
    diffs = np.array([c - b for c, b in pairs])
    mean, se = diffs.mean(), diffs.std(ddof=1) / np.sqrt(len(diffs))
    per_split = ", ".join(f"{c:.3f}/{b:.3f}" for c, b in pairs)
    return (f"; per split CNN/BoVW {per_split}; paired difference {mean:+.3f} ± {se:.3f} (standard error over "
            f"{len(diffs)} splits; CNN ahead on {sum(d > 0 for d in diffs)}, behind on {sum(d < 0 for d in diffs)})")
