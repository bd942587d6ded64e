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
