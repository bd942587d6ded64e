"""Object name -> the WordNet sense a person means when handing a robot that object, and a
description of it from WordNet (offline) for the text models.

Each noun sense of the name is scored from what WordNet offers (no per-word rules):
- how often the name is used in that sense (SemCor counts, `Lemma.count()`, add-one smoothed);
- where the sense sits in the hypernym hierarchy: a physical object, an artifact of a kind a
  hand holds (implement, container, device, covering, toiletry, toy...), food, a substance, or
  a living thing, a body part, an abstraction, something large (a structure, a vehicle, a
  machine);
- whether it is a part of something else (WordNet's part holonyms);
- its gloss: words of size and handling ("small", "hand", "portable", "handle") and of the
  household ("home", "kitchen", "table");
- a hint from the user ("iron (for clothes)"): hint words found in the gloss, examples, lemma
  names or hypernym names.
The highest score wins; the alternatives come with their scores. An explicit sense
(`sense="iron.n.04"`) bypasses the ranking.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

from datamodules import wordnet
from graspkit.errors import GraspkitError

# Hypernym roots and their weights (natural-log points added to the frequency prior).
# kinds of artifact a hand holds; sports equipment (golf clubs, home plate, baseball gloves) is
# left out: the objects are a household's
HELD = ["implement.n.01", "container.n.01", "device.n.01", "covering.n.02", "toiletry.n.01", "plaything.n.01",
        "game_equipment.n.01", "fastener.n.02", "tableware.n.01", "cutlery.n.02", "instrument.n.01", "article.n.02",
        "commodity.n.01",
        "jewelry.n.01", "fabric.n.01", "paper.n.01", "cord.n.01"]
LARGE = ["structure.n.01", "conveyance.n.03", "machine.n.01", "facility.n.01", "furniture.n.01",
         "geological_formation.n.01", "body_of_water.n.01"]
FOOD = ["food.n.01", "food.n.02", "edible_fruit.n.01", "produce.n.01", "plant_part.n.01"]
LIVING = ["organism.n.01", "person.n.01", "causal_agent.n.01"]
WEIGHTS = {
    "held": 3.0,  # an artifact of a kind a hand holds
    "artifact": 1.0,
    "food": 3.0,
    "object": 0.5,  # any physical object
    "substance": -0.5,
    "large": -2.0,
    "living": -3.0,
    "body": -3.0,
    "abstract": -3.0,  # not a physical entity at all
    "part": -1.0,  # a part of something else (a bottle's cork, a car's shock absorber)
    "gloss_hand": 1.0,
    "gloss_home": 1.0,
    "hint": 4.0,  # times the share of the hint's words that the sense matches
}
HAND_WORDS = {"small", "hand", "handheld", "portable", "handle", "handles", "held"}
HOME_WORDS = {"home", "household", "kitchen", "domestic", "table"}
STOP = {"a", "an", "the", "for", "of", "to", "with", "in", "on", "and", "or", "used", "that", "is", "as"}


@dataclass
class ObjectSense:
    synset: str
    lexname: str
    gloss: str
    text: str
    alternatives: list[dict] = field(default_factory=list)  # [{"synset", "score", "gloss"}], best first
    score: float | None = None


def parse_name(name: str) -> tuple[str, str]:
    """'iron (for clothes)' -> ('iron', 'for clothes'); 'iron' -> ('iron', '')."""
    m = re.fullmatch(r"\s*([^()]*?)\s*(?:\((.*)\))?\s*", name or "")
    word, hint = (m.group(1), m.group(2) or "") if m else (name, "")
    return " ".join(word.lower().split()), hint.strip()


def _closure(name: str, cache: dict) -> set[str]:
    """Every hypernym of a synset, itself included."""
    seen, todo = set(), [name]
    while todo:
        s = todo.pop()
        if s in seen:
            continue
        seen.add(s)
        info = cache.get(s) or wordnet.synset(s)
        cache[s] = info
        todo.extend(info["hypernyms"] if info else [])
    return seen


def _stems(text: str) -> set[str]:
    from datamodules.text_tokens import _stem

    return {_stem(w) for w in re.findall(r"[a-z]+", text.lower()) if w not in STOP and len(w) > 1}


def features(sense: dict, cache: dict) -> dict[str, bool]:
    up = _closure(sense["name"], cache)
    artifact = "artifact.n.01" in up
    gloss_words = set(re.findall(r"[a-z]+", sense["definition"].lower()))
    return {
        "held": artifact and any(r in up for r in HELD),
        "artifact": artifact,
        "food": any(r in up for r in FOOD) or sense["lexname"] == "noun.food",
        "object": "physical_entity.n.01" in up,
        "substance": sense["lexname"] == "noun.substance",
        "large": any(r in up for r in LARGE),
        "living": any(r in up for r in LIVING) or sense["lexname"] in ("noun.animal", "noun.person", "noun.plant"),
        "body": sense["lexname"] == "noun.body",
        "abstract": "physical_entity.n.01" not in up,
        "part": bool(sense.get("part_of")),
        "gloss_hand": bool(gloss_words & HAND_WORDS),
        "gloss_home": bool(gloss_words & HOME_WORDS),
    }


def score_senses(word: str, hint: str = "") -> list[tuple[float, dict]]:
    senses = wordnet.noun_synsets("_".join(word.split()))
    if not senses:
        return []
    total = sum(s["count"] for s in senses)
    cache: dict = {}
    hint_stems = _stems(hint)
    scored = []
    for s in senses:
        value = math.log((s["count"] + 1) / (total + len(senses)))
        for key, on in features(s, cache).items():
            value += WEIGHTS[key] if on else 0.0
        if hint_stems:
            names = " ".join([*s["lemmas"], *(n.split(".")[0] for n in _closure(s["name"], cache))]).replace("_", " ")
            told = _stems(" ".join([s["definition"], *s["examples"], names]))
            value += WEIGHTS["hint"] * len(hint_stems & told) / len(hint_stems)
        scored.append((value, s))
    scored.sort(key=lambda vs: -vs[0])  # stable: WordNet's order breaks ties
    return scored


def describe(sense: dict) -> str:
    """The description fed to a text model: gloss, usage examples and what kind of thing it is
    (two lemmas of each hypernym), like the dictionary entries the models were trained on."""
    hypernyms = []
    for h in sense["hypernyms"]:
        info = wordnet.synset(h)
        hypernyms += [n.replace("_", " ") for n in (info["lemmas"][:2] if info else [])]
    return ". ".join([sense["definition"], *sense["examples"], *hypernyms])


def lookup_object(name: str, sense: str | None = None) -> ObjectSense:
    word, hint = parse_name(name)
    if not word:
        raise GraspkitError("empty object name")
    scored = score_senses(word, hint)
    if not scored:
        raise GraspkitError(f"unknown word: {word!r} is not a noun in WordNet")
    alternatives = [{"synset": s["name"], "score": round(v, 3), "gloss": s["definition"]} for v, s in scored]
    if sense is not None:
        chosen = next((s for _, s in scored if s["name"] == sense), None)
        if chosen is None:
            raise GraspkitError(f"{sense!r} is not a sense of {word!r}: {', '.join(a['synset'] for a in alternatives)}")
        value = next(v for v, s in scored if s is chosen)
    else:
        value, chosen = scored[0]
    return ObjectSense(chosen["name"], chosen["lexname"], chosen["definition"], describe(chosen),
                       [a for a in alternatives if a["synset"] != chosen["name"]], round(value, 3))
