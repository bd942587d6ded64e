"""The task contract, written down: what a task's runner, datamodule and predictor provide.

`graspkit.registry` finds the tasks; `train.py` instantiates the runner and the datamodule from
the configs; `predict.py`, `graspkit.load_export` and the server call the predictor. The contract
test (tests/test_contract.py) checks every task against these protocols.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol, runtime_checkable


@runtime_checkable
class TaskRunner(Protocol):
    """The training side of a task (graspkit/tasks/<name>/runner.py)."""

    name: str

    def cross_validate(self, model, dm: "TaskData", protocol) -> Any:
        """Run the task's protocol (graspkit.protocol_runner.run_protocol) for one model config;
        returns what `evaluate` reads (out-of-fold outputs)."""

    def evaluate(self, result, dm: "TaskData", out: Path, model_name: str) -> dict[str, float]:
        """Flat metrics (`eval/...`, `cv/...`) and the task's artifacts in `out`."""

    # The export (graspkit.training.fit_and_export fits and writes it, for every task and model):
    export_io: tuple  # the ONNX graph's (input name, output name or names)

    def final_data(self, dm: "TaskData", cfg) -> tuple:
        """(inputs, targets) the exported model is fitted on."""

    def export_metadata(self, dm: "TaskData", cfg) -> dict:
        """The task's model.json entries (labels, the preprocessing predict repeats). Optional
        beside it: `fitted_metadata(est, dm, X, folder)` for entries that need the fitted model,
        `check_fit(est, X, y)` naming what makes a fit degenerate (it is then refitted with a
        new seed), and `nets_only = True` for a task whose models are all nets."""

    def print_report(self, metrics: dict, model_name: str, paper: dict, out: Path) -> None:
        """The console table: ours beside the paper's."""


@runtime_checkable
class TaskData(Protocol):
    """A task's LightningDataModule: the whole dataset for the protocol, one fold for a net."""

    name: str
    inputs: Any  # object array: one input per sample (text, image, cloud)

    def setup(self, stage: str | None = None) -> None: ...

    def encode(self, inputs) -> Any:
        """Inputs -> the net's input tensor (datamodules.preprocessing: shared with predict)."""

    def set_fold(self, inputs, targets, extra_inputs=()) -> None:
        """Build the training set (and a net's vocabulary) from one fold's training samples."""

    def model_kwargs(self) -> dict:
        """What the fold gives the LightningModule's constructor (classes, channels, embeddings)."""


@runtime_checkable
class Predictor(Protocol):
    """Inference from an export folder alone (graspkit/tasks/<name>/predictor.py, class
    `Predictor`): no training code, Lightning or Hydra; torch only if the export needs it."""

    meta: dict  # the export's model.json

    def predict_input(self, kind: str, value: str, options: dict) -> Any:
        """One predict.py input (`kind` from the task spec's inputs: a text, or a file path) ->
        a JSON-able result (dict or list of dicts); keys starting with `_` are for `save` only."""

    def predict_batch(self, kind: str, values: list[str], options: dict) -> list:
        """Many inputs in one call (the same results, in order)."""

    def raw_outputs(self, inputs) -> dict:
        """The export's raw outputs for a list of dataset inputs (`TaskData.inputs` items), keyed as
        `outputs_of` keys the in-memory model's: the contract test checks they are the same."""

    def describe(self, result) -> str:
        """The result as the lines predict.py prints without --json."""

    def save(self, result, out: Path, stem: str) -> list[Path]:
        """Pictures (overlays, maps, clouds) of a result into `out`."""


def outputs_of(est, inputs) -> dict:
    """A fitted estimator's raw outputs for dataset inputs: its `predict_outputs` (dense-output
    models and every net), else a classifier's {"probabilities": predict_proba}."""
    if hasattr(est, "predict_outputs"):
        return est.predict_outputs(inputs)
    return {"probabilities": est.predict_proba(inputs)}
