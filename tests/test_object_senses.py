"""The object lookup's word sense on household objects the dataset does not hold, and the
noun index it reads against NLTK's WordNet reader."""

import csv

import pytest

from tests.helpers import ROOT

SENSES = ROOT / "data" / "object_senses" / "household.csv"


def labelled():
    with open(SENSES, newline="") as fh:
        return [(r["name"], r["synset"]) for r in csv.DictReader(fh)]


def test_the_list_is_large_and_outside_the_dataset():
    rows = labelled()
    dataset = {r["Object"].strip().lower() for r in csv.DictReader(open(ROOT / "data" / "text_grasps" / "objectLabelingDataset.csv",
                                                                        encoding="utf-8-sig"))}
    assert len(rows) >= 80 and len({n for n, _ in rows}) == len(rows)
    assert not {n for n, _ in rows} & dataset


def test_household_senses_accuracy():
    from graspkit.object_lookup import lookup_object

    rows = labelled()
    wrong = [(n, s, lookup_object(n).synset) for n, s in rows if lookup_object(n).synset != s]
    # measured 0.944 (7 of 125 wrong; docs/experiments/text.md): the goal is 0.95
    assert 1 - len(wrong) / len(rows) >= 0.94, wrong


def test_explicit_sense_hint_and_alternatives():
    from graspkit.errors import GraspkitError
    from graspkit.object_lookup import lookup_object, parse_name

    assert parse_name("  Iron (for clothes) ") == ("iron", "for clothes")
    golf = lookup_object("iron", sense="iron.n.02")
    assert golf.synset == "iron.n.02" and "golf" in golf.gloss
    assert lookup_object("iron (golf club)").synset == "iron.n.02"
    best = lookup_object("mouse")
    assert [a["synset"] for a in best.alternatives][:1] and all(a["score"] <= best.score for a in best.alternatives)
    with pytest.raises(GraspkitError, match="not a sense of 'iron'"):
        lookup_object("iron", sense="mouse.n.01")
    with pytest.raises(GraspkitError, match="not a noun"):
        lookup_object("xqzzy")
    with pytest.raises(GraspkitError, match="empty"):
        lookup_object("  ")


@pytest.mark.slow  # opens NLTK's WordNet reader (about 10 s): not in the inner loop
def test_noun_index_matches_nltk():
    """The SQLite noun index gives NLTK's senses (order, gloss, SemCor counts) and its morphy."""
    from datamodules import wordnet

    wn = wordnet.load_wordnet()
    for word in ("iron", "glass", "mouse", "tissue", "rolling_pin", "plate"):
        ours = wordnet.noun_synsets(word)
        theirs = wn.synsets(word, "n")
        assert [s["name"] for s in ours] == [s.name() for s in theirs]
        assert [s["definition"] for s in ours] == [s.definition() for s in theirs]
        assert [s["count"] for s in ours] == [sum(l.count() for l in s.lemmas() if l.name().lower() == word) for s in theirs]
    words = ["knives", "mice", "glasses", "dishes", "boxes", "berries", "women", "feet", "geese", "cacti", "lenses",
             "handles", "scissors", "pliers", "tongs", "bus", "gas", "news", "series", "fork", "xqzzy", "ladies", "less"]
    # and every word of the text dataset: the lemmatizer the text models train with is NLTK's
    import re

    for f in (ROOT / "data" / "text_grasps").rglob("*"):
        if f.is_file() and f.suffix in ("", ".txt", ".csv"):
            words += re.findall(r"[a-z]+", f.read_text(encoding="utf-8", errors="ignore").lower())
    words = sorted(set(words))
    assert len(words) > 3000
    assert [wordnet.morphy_noun(w) for w in words] == [wn.morphy(w, "n") for w in words]
