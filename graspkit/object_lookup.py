"""Object name -> a description from WordNet (offline), choosing the sense that denotes a
graspable physical thing rather than blindly the first noun sense — the paper's main failure
(its example: 'sponge', whose first dictionary sense may be the animal)."""

from __future__ import annotations

from dataclasses import dataclass

from graspkit.errors import GraspkitError
from datamodules.wordnet import load_wordnet

# Lexicographer files in order of preference for a thing a hand can hold.
GRASPABLE = ["noun.artifact", "noun.food", "noun.plant", "noun.object", "noun.substance"]


@dataclass
class ObjectSense:
    synset: str
    lexname: str
    gloss: str
    text: str
    alternatives: list[str]


def lookup_object(name: str) -> ObjectSense:
    query = "_".join(name.strip().lower().split())
    if not query:
        raise GraspkitError("empty object name")
    wn = load_wordnet()
    senses = wn.synsets(query, pos="n")
    if not senses:
        raise GraspkitError(f"unknown word: {name!r} is not a noun in WordNet")
    ranked = sorted(
        enumerate(senses),
        key=lambda item: (GRASPABLE.index(item[1].lexname()) if item[1].lexname() in GRASPABLE else len(GRASPABLE), item[0]),
    )
    best = ranked[0][1]
    # The description fed to the model: the gloss, usage examples and what kind of thing it
    # is (hypernym lemmas), like the dictionary entries the models were trained on.
    hypernyms = [l.replace("_", " ") for h in best.hypernyms() for l in h.lemma_names()[:2]]
    parts = [best.definition(), *best.examples(), *hypernyms]
    return ObjectSense(best.name(), best.lexname(), best.definition(), ". ".join(parts),
                       [s.name() for s in senses if s != best])
