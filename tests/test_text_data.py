import numpy as np
import pytest

from datamodules.text_grasps import GRASP_NAMES, accepted_labels, load_text_grasps
from graspkit.errors import GraspkitError
from tests.helpers import DESCRIPTIONS, VOTES

LATERAL, WRAP, TRIPOD, WRITING = range(4)


def test_dataset_shape(text_dataset):
    assert len(text_dataset.objects) == 100
    assert all(len(d) == 9 for d in text_dataset.descriptions)
    assert (text_dataset.votes.sum(axis=1) >= 19).all()  # 20 votes per object (a few left one blank)
    # The paper: "for 74 objects, the most suitable grasping pose was determined by an absolute majority"
    assert int(text_dataset.absolute_majority.sum()) == 74


def index(ds, name):
    return ds.objects.index(name)


def test_lenient_rule_absolute_majority(text_dataset):
    # Acorn: votes lateral 1, medium wrap 4, tripod 15, writing 0 -> only tripod is right.
    i = index(text_dataset, "Acorn")
    assert list(text_dataset.votes[i]) == [1, 4, 15, 0]
    assert text_dataset.accepted[i] == frozenset({TRIPOD})


def test_lenient_rule_without_majority(text_dataset):
    # Apple: 1 / 10 / 6 / 3 -> label medium wrap (10 is not > 10), second most voted tripod.
    i = index(text_dataset, "Apple")
    assert list(text_dataset.votes[i]) == [1, 10, 6, 3]
    assert text_dataset.labels[i] == WRAP
    assert text_dataset.accepted[i] == frozenset({WRAP, TRIPOD})


def test_lenient_rule_ties_for_second():
    # label lateral 7, then two grasps tied at 6: every tied grasp is accepted.
    assert accepted_labels(WRITING, np.array([6, 6, 0, 7])) == frozenset({LATERAL, WRAP, WRITING})
    assert accepted_labels(TRIPOD, np.array([0, 0, 11, 9])) == frozenset({TRIPOD})


def test_misspelled_vote_row_is_joined(text_dataset):
    # objectLabelingDataset.csv spells it "Wine glas"; its instruction names the wine glass.
    i = index(text_dataset, "Wine glass")
    assert text_dataset.votes[i].sum() == 20 and text_dataset.labels[i] == WRAP


def test_grasp_names():
    assert GRASP_NAMES == ["lateral", "medium_wrap", "tripod", "writing_tripod"]


def test_missing_file(tmp_path):
    with pytest.raises(GraspkitError, match="not found"):
        load_text_grasps(tmp_path / "nope", VOTES)


def test_corrupt_files(tmp_path):
    binary = tmp_path / "binary"
    binary.write_bytes(b"\xff\xfe\x00\x81garbage")
    with pytest.raises(GraspkitError, match="not UTF-8"):
        load_text_grasps(binary, VOTES)
    wrong = tmp_path / "wrong.csv"
    wrong.write_text("a;b;c\n1;2;3\n")
    with pytest.raises(GraspkitError, match="missing columns"):
        load_text_grasps(wrong, VOTES)
    with pytest.raises(GraspkitError, match="expected a CSV"):
        load_text_grasps(DESCRIPTIONS, wrong)


def test_bad_label_and_missing_votes(tmp_path):
    lines = DESCRIPTIONS.read_text(encoding="utf-8-sig").splitlines()
    bad = tmp_path / "bad"
    bad.write_text("\n".join([lines[0], lines[1].rsplit(";", 1)[0] + ";7"]) + "\n")
    with pytest.raises(GraspkitError, match="not 0-3"):
        load_text_grasps(bad, VOTES)
    votes = tmp_path / "votes.csv"
    votes.write_text("Type,GraspType,Object,Reponses,Instruction\nHold,Lateral,Nothing,1,x\n")
    with pytest.raises(GraspkitError, match="no votes for"):
        load_text_grasps(DESCRIPTIONS, votes)
