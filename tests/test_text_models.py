"""Every text model: fit/predict on a real fold, export round trip, predictions valid."""

import numpy as np
import pytest
from sklearn.model_selection import StratifiedKFold

from graspkit import export as ex
from models.text_classical import BM25PlusText, NaiveBayesText, TfidfGloveSVMText, TfidfSVMText

CLASSICAL = [NaiveBayesText, BM25PlusText, TfidfSVMText, TfidfGloveSVMText]


@pytest.fixture(scope="module")
def fold(texts_labels):
    texts, labels = texts_labels
    train, test = next(StratifiedKFold(5, shuffle=True, random_state=0).split(texts, labels))
    return texts[train], labels[train], texts[test], labels[test]


@pytest.mark.parametrize("cls", CLASSICAL, ids=lambda c: c.__name__)
def test_fit_predict_small_fold(cls, fold):
    Xtr, ytr, Xte, yte = fold
    model = cls().fit(Xtr, ytr)
    pred = model.predict(Xte)
    proba = model.predict_proba(Xte)
    assert pred.shape == yte.shape and set(pred) <= set(range(4))
    assert proba.shape == (len(Xte), 4) and np.all(np.isfinite(proba))
    np.testing.assert_allclose(proba.sum(axis=1), 1.0, atol=1e-6)
    assert np.array_equal(pred, model.classes_[proba.argmax(axis=1)])
    # Real signal: well above the 4-class chance level on held-out objects.
    assert (pred == yte).mean() >= 0.5
    # And the model fits its training objects.
    assert (model.predict(Xtr) == ytr).mean() >= 0.8


@pytest.mark.parametrize("cls", CLASSICAL, ids=lambda c: c.__name__)
def test_skops_round_trip(cls, fold, tmp_path):
    Xtr, ytr, Xte, _ = fold
    model = cls().fit(Xtr, ytr)
    ex.save_estimator(model, tmp_path)
    loaded = ex.load_estimator(tmp_path, ex.SKOPS_FILE, "text")
    np.testing.assert_allclose(loaded.predict_proba(Xte), model.predict_proba(Xte), atol=1e-12)


def test_skops_refuses_untrusted_types(tmp_path):
    from pathlib import PurePosixPath

    import skops.io as sio

    from graspkit.errors import GraspkitError

    # A type graspkit never writes (here a pathlib path) is refused, not loaded.
    sio.dump({"x": PurePosixPath("/etc")}, tmp_path / ex.SKOPS_FILE)
    with pytest.raises(GraspkitError, match="does not trust"):
        ex.load_estimator(tmp_path, ex.SKOPS_FILE, "text")
    (tmp_path / ex.SKOPS_FILE).write_bytes(b"not a zip")
    with pytest.raises(GraspkitError, match="not a readable skops file"):
        ex.load_estimator(tmp_path, ex.SKOPS_FILE, "text")


def test_glove_from_text_file(tmp_path):
    """Any GloVe text file works (the paper's glove.6B.100d.txt); here: real vectors, subset."""
    from datamodules.embeddings import load_keyed_vectors

    kv = load_keyed_vectors()
    words = ["apple", "pen", "knife", "cup"]
    path = tmp_path / "glove.small.txt"
    path.write_text("".join(w + " " + " ".join(f"{v:.6f}" for v in kv[w]) + "\n" for w in words))
    small = load_keyed_vectors(str(path))
    assert small.vector_size == 50 and list(small.index_to_key) == words
    np.testing.assert_allclose(small["knife"], kv["knife"], atol=1e-5)
    # The packaged vectors are the real GloVe: related words are closer than unrelated ones.
    assert kv.similarity("apple", "banana") > kv.similarity("apple", "stapler")


def test_tfidf_svm_as_plain_arrays_is_the_fitted_pipeline(fold, tmp_path):
    """models.linear_text: the same probabilities as the scikit-learn pipeline on held-out objects
    (whose texts hold words the fit never saw), after a save / load round trip."""
    from models.linear_text import TfidfSVMArrays

    Xtr, ytr, Xte, _ = fold
    model = TfidfSVMText().fit(Xtr, ytr)
    model.to_arrays(Xte[:3]).save(tmp_path / "model.npz")
    arrays = TfidfSVMArrays.load(tmp_path / "model.npz")
    texts = list(Xte) + ["a zyzzyva of quux", ""]  # no known word: the intercepts alone, as the pipeline
    np.testing.assert_allclose(arrays.predict_proba(texts), model.predict_proba(texts), atol=1e-9)
    np.testing.assert_array_equal(arrays.classes[arrays.decision_scores(texts).argmax(1)], model.predict(texts))
    (tmp_path / "bad.npz").write_bytes(b"not a zip")
    with pytest.raises(Exception, match="not a readable tf-idf SVM export"):
        TfidfSVMArrays.load(tmp_path / "bad.npz")


def test_a_cold_text_prediction_imports_no_scikit_learn_scipy_or_nltk(tmp_path):
    """The default text export (text_svm) serves plain arrays: predicting from it loads none of the
    libraries that made a cold prediction take 3 s (the import check; the time: benchmarks/text_benchmark.py)."""
    import json
    import subprocess
    import sys

    from hydra.utils import instantiate

    from graspkit import registry
    from graspkit.model_factory import build_model
    from graspkit.training import fit_and_export, instantiate_datamodule
    from tests.helpers import ROOT, compose_train

    cfg = compose_train(tmp_path / "run", "task=text", "model=text_svm", *registry.get("text").smoke, "logger=none")
    dm = instantiate_datamodule(cfg)
    dm.setup()
    folder = fit_and_export(instantiate(cfg.task.runner), build_model(cfg, dm), dm, tmp_path / "export", cfg).folder
    meta = json.loads((folder / "model.json").read_text())
    assert meta["format"] == "arrays" and meta["artifact"] == "model.npz" and (folder / meta["skops_artifact"]).is_file()
    code = ("import sys, graspkit\n"
            "result = graspkit.load_export(sys.argv[1]).predict_input('text', 'a pen with an ink cartridge', {})\n"
            "print(result['grasp'], ','.join(m for m in ('sklearn', 'scipy', 'nltk', 'skops', 'torch') if m in sys.modules))\n")
    proc = subprocess.run([sys.executable, "-c", code, str(folder)], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    grasp, heavy = proc.stdout.strip().split(" ")[0], proc.stdout.strip().split(" ")[1:]
    assert grasp in meta["label_names"] and heavy == [], proc.stdout
