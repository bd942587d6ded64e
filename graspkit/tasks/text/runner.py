"""Text -> grasp type: the paper's protocol, metrics, artifacts and export."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from omegaconf import DictConfig

from evaluation.classification import (
    confusion,
    consistency_marks,
    lenient_correct,
    mean_std,
    per_class_precision_recall,
    plot_confusion,
)
from graspkit.errors import GraspkitError
from graspkit.model_factory import ModelSpec
from graspkit.protocol_runner import ProtocolPredictions, class_predictions, run_protocol
from graspkit.report import Column, results_table, show

TASK = "text"


# The README's table (scripts/readme_results.py): one row per model
README_COLUMNS = [Column("cv/acc_lenient", "lenient accuracy"), Column("cv/acc_strict", "strict accuracy"),
                  Column("cv/acc_lenient_no_majority", "lenient, objects without a majority grasp")]


class TextTask:
    name = TASK

    def cross_validate(self, model: ModelSpec, dm, protocol) -> ProtocolPredictions:
        check_neural_options(model, dm)
        X, make = dm.texts, model.make
        if dm.augment_power_precision:  # objects by index, so training texts can be augmented
            X, make = np.arange(len(dm.labels)), lambda k: _Augmenting(model.make(k), dm)
        results = run_protocol(make, X, dm.labels, protocol, transductive_inputs=model.transductive,
                               desc=f"{model.name} CV", state=model.protocol_state())
        return class_predictions(results, protocol.n_repeats, len(dm.labels), len(dm.label_names))

    def evaluate(self, result: ProtocolPredictions, dm, out: Path, model_name: str) -> dict:
        preds = result.predictions
        lenient = lenient_correct(preds, dm.accepted)
        strict = preds == dm.labels[None, :]
        metrics = {}
        for key, values in (("acc_lenient", lenient.mean(axis=1)), ("acc_strict", strict.mean(axis=1))):
            metrics[f"cv/{key}_mean"], metrics[f"cv/{key}_std"] = mean_std(values)
        majority = dm.dataset.absolute_majority
        metrics["cv/acc_lenient_no_majority_mean"] = float(lenient[:, ~majority].mean())
        metrics["cv/repeats"] = int(preds.shape[0])
        marks = consistency_marks(lenient)
        for mark, key in (("✓", "always"), ("○", "sometimes"), ("×", "never")):
            metrics[f"cv/objects_{key}_right"] = int(sum(m == mark for m in marks))
        matrix = confusion(dm.labels, preds, len(dm.label_names))
        precision, recall = per_class_precision_recall(matrix)
        for name, p, r in zip(dm.label_names, precision, recall):
            metrics[f"cv/precision_{name}"], metrics[f"cv/recall_{name}"] = float(p), float(r)

        with open(out / "per_object.csv", "w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(["object", "label", "accepted", "lenient_rate", model_name])
            for i, obj in enumerate(dm.objects):
                accepted = " or ".join(dm.label_names[a] for a in sorted(dm.accepted[i]))
                writer.writerow([obj, dm.label_names[dm.labels[i]], accepted, f"{lenient[:, i].mean():.2f}", marks[i]])
        np.save(out / "cv_predictions.npy", preds)
        plot_confusion(matrix, dm.label_names, out / "confusion_matrix.png",
                       f"{model_name}: out-of-fold predictions, {preds.shape[0]} repeats")
        return metrics

    # ------------------------------------------------------------------ export (graspkit.training.fit_and_export)
    export_io = ("token_ids", "scores")  # the ONNX graph's input and output names

    def final_data(self, dm, cfg: DictConfig):
        """The exported model trains on every object."""
        return dm.training_texts(np.arange(len(dm.labels))), dm.labels

    def export_metadata(self, dm, cfg: DictConfig) -> dict:
        return {"label_names": dm.label_names, "preprocessing": dict(dm.preprocessing),
                "data": {"descriptions": str(dm.descriptions_path.name), "objects": len(dm.labels),
                         "sources": dm.sources, "augment_power_precision": dm.augment_power_precision}}

    def print_report(self, metrics: dict, model_name: str, paper: dict, out: Path) -> None:
        table = results_table(f"text -> grasp type: {model_name} ({metrics['cv/repeats']} x stratified k-fold CV)")
        for key in ("acc_lenient", "acc_strict"):
            mean, std = metrics[f"cv/{key}_mean"], metrics[f"cv/{key}_std"]
            ref = paper.get(f"cv/{key}_mean")
            table.add_row(key, f"{mean:.3f} ± {std:.3f}", "" if ref is None else f"{ref:.2f}")
        table.add_row("objects ✓ / ○ / ×",
                      f"{metrics['cv/objects_always_right']} / {metrics['cv/objects_sometimes_right']} / {metrics['cv/objects_never_right']}", "")
        show(table, out)


def check_neural_options(model: ModelSpec, dm) -> None:
    """The options that only shape a neural model's training samples must not be silently
    ignored by a classical one (an ablation would report a change that never happened)."""
    if model.is_net:
        return
    if dm.train_documents != "object" or dm.vote_targets:
        raise GraspkitError(f"data.train_documents={dm.train_documents} / data.vote_targets={dm.vote_targets} "
                            f"apply to neural models only; {model.name} trains on whole documents and "
                            "majority labels (use data.train_documents=object data.vote_targets=false)")


class _Augmenting:
    """Wraps an estimator so training texts get the power/precision word of their own
    labels (datamodule.training_texts) while test texts stay as they are."""

    def __init__(self, est, dm):
        self.est, self.dm = est, dm

    @property
    def classes_(self):
        return self.est.classes_

    def fit(self, index, y, **kwargs):
        if "extra_X" in kwargs:
            kwargs["extra_X"] = self.dm.texts[np.asarray(kwargs["extra_X"], dtype=int)]
        self.est.fit(self.dm.training_texts(np.asarray(index, dtype=int)), y, **kwargs)
        return self

    def predict(self, index):
        return self.est.predict(self.dm.texts[np.asarray(index, dtype=int)])

    def predict_proba(self, index):
        return self.est.predict_proba(self.dm.texts[np.asarray(index, dtype=int)])
