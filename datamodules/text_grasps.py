"""Reader for the TextBasedGrasps dataset (descriptions + crowd votes) and the paper's lenient rule.

Label rule (paper, Sec. IV-D): an object whose grasp got an absolute majority (more than 10
of its 20 votes) is correct only when predicted as that grasp; any other object is also
correct when predicted as its second most-voted grasp. Where votes tie for second place
every tied grasp is accepted (the paper does not say; ties are rare and this is the
reading that does not depend on row order).
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from perception.errors import GraspkitError

GRASP_NAMES = ["lateral", "medium_wrap", "tripod", "writing_tripod"]
POWER_PRECISION = {0: "power", 1: "power", 2: "precision", 3: "precision"}
SOURCES = [
    "Wikipedia", "Wiktionary", "WordNet", "Collins", "MerriamWebster",
    "Macmillan", "Dictionary", "AmericanHeritage", "Lexico",
]
VOTE_NAMES = {"lateral": 0, "mediumwrap": 1, "tripod": 2, "writing": 3, "writingtripod": 3}
ABSOLUTE_MAJORITY = 10  # more than this many of 20 votes


@dataclass
class TextGraspDataset:
    objects: list[str]
    descriptions: list[dict[str, str]]  # per object: source -> text ('' when missing)
    labels: np.ndarray  # (N,) int grasp index
    votes: np.ndarray  # (N, 4) int vote counts
    accepted: list[frozenset[int]] = field(default_factory=list)  # lenient-rule label sets

    @property
    def absolute_majority(self) -> np.ndarray:
        return self.votes[np.arange(len(self.labels)), self.labels] > ABSOLUTE_MAJORITY

    def text(self, i: int, sources: list[str] | None = None) -> str:
        """All chosen sources of object i concatenated (the paper's per-object document), one
        source per line so models that want single descriptions can split them again."""
        chosen = sources or SOURCES
        return "\n".join(self.descriptions[i][s] for s in chosen if self.descriptions[i].get(s))


def accepted_labels(label: int, votes: np.ndarray) -> frozenset[int]:
    if votes[label] > ABSOLUTE_MAJORITY:
        return frozenset({label})
    order = np.argsort(-votes, kind="stable")
    second = votes[order[1]]
    tied_second = {int(g) for g in range(len(votes)) if votes[g] >= second}
    return frozenset(tied_second | {int(label)})


def _read_text(path: Path) -> str:
    path = Path(path)
    if not path.is_file():
        raise GraspkitError(f"dataset file not found: {path}")
    try:
        return path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise GraspkitError(f"{path} is not UTF-8 text ({exc.reason})") from None


_INSTRUCTION = re.compile(r"how would you hold (?:an? |the )?(.+?)\?*$", re.IGNORECASE)


def _key(name: str) -> str:
    return " ".join(name.lower().split())


def read_votes(path: Path) -> dict[str, np.ndarray]:
    rows = list(csv.DictReader(io.StringIO(_read_text(path))))
    if not rows or not {"GraspType", "Object"} <= set(rows[0]):
        raise GraspkitError(f"{path}: expected a CSV with columns GraspType, Object, Reponses")
    count_col = "Reponses" if "Reponses" in rows[0] else "Responses"
    votes: dict[str, np.ndarray] = {}
    for n, row in enumerate(rows, start=2):
        grasp = VOTE_NAMES.get(row["GraspType"].strip().lower().replace(" ", ""))
        if grasp is None:
            raise GraspkitError(f"{path}:{n}: unknown grasp type {row['GraspType']!r}")
        try:
            count = int(row[count_col])
        except (TypeError, ValueError):
            raise GraspkitError(f"{path}:{n}: vote count {row.get(count_col)!r} is not an integer") from None
        counts = votes.setdefault(_key(row["Object"]), np.zeros(4, dtype=int))
        counts[grasp] += count
        # The original file spells one object "Wine glas"; its Instruction column names it
        # correctly ("How would you hold a wine glass?"), so that name maps to the same votes.
        match = _INSTRUCTION.match(row.get("Instruction") or "")
        if match:
            votes.setdefault(_key(match.group(1)), counts)
    return votes


def read_descriptions(path: Path) -> tuple[list[str], list[dict[str, str]], np.ndarray]:
    reader = csv.DictReader(io.StringIO(_read_text(path)), delimiter=";")
    header = reader.fieldnames or []
    missing = [c for c in ["Object", *SOURCES, "Grasp"] if c not in header]
    if missing:
        raise GraspkitError(f"{path}: not a descriptions file, missing columns {', '.join(missing)}")
    objects, descriptions, labels = [], [], []
    for n, row in enumerate(reader, start=2):
        try:
            label = int(row["Grasp"])
        except (TypeError, ValueError):
            raise GraspkitError(f"{path}:{n}: Grasp {row.get('Grasp')!r} is not 0-3") from None
        if not 0 <= label < len(GRASP_NAMES):
            raise GraspkitError(f"{path}:{n}: Grasp {label} is not 0-3")
        objects.append(row["Object"].strip())
        descriptions.append({s: (row[s] or "").strip() for s in SOURCES})
        labels.append(label)
    if not objects:
        raise GraspkitError(f"{path}: no objects")
    return objects, descriptions, np.asarray(labels)


def load_text_grasps(descriptions_path: Path, votes_path: Path) -> TextGraspDataset:
    objects, descriptions, labels = read_descriptions(descriptions_path)
    votes_by_name = read_votes(votes_path)
    unmatched = [o for o in objects if _key(o) not in votes_by_name]
    if unmatched:
        raise GraspkitError(f"{votes_path}: no votes for {', '.join(unmatched[:5])}")
    votes = np.stack([votes_by_name[_key(o)] for o in objects])
    accepted = [accepted_labels(int(l), v) for l, v in zip(labels, votes)]
    return TextGraspDataset(objects, descriptions, labels, votes, accepted)
