"""Predict with an exported model (logs/.../export), without the training code's data.

    python predict.py EXPORT_DIR --text "a small hand tool with a blade" [--json]
    python predict.py EXPORT_DIR --object stapler [--json]
"""

from __future__ import annotations

import argparse
import json
import sys

from graspkit.errors import GraspkitError, run_cli


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line and exit 2, like every other bad input
        sys.stderr.write(f"error: {message}\n")
        raise SystemExit(2)


def parse_args(argv=None):
    p = _Parser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("export_dir", help="an export folder written by train.py (…/export)")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--text", help="a description of the object")
    src.add_argument("--object", help="an object name, described from WordNet (offline)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    return p.parse_args(argv)


def main(argv=None) -> dict:
    args = parse_args(argv)
    from graspkit.export import read_meta

    meta = read_meta(args.export_dir)
    if meta["task"] != "text":
        raise GraspkitError(f"{args.export_dir} is a '{meta['task']}' export; this predictor handles text exports")
    from graspkit.tasks.text_predict import TextPredictor

    predictor = TextPredictor(args.export_dir)
    result = {}
    text = args.text
    if args.object is not None:
        from graspkit.object_lookup import lookup_object

        sense = lookup_object(args.object)
        text = sense.text
        result.update(object=args.object, synset=sense.synset, lexname=sense.lexname, gloss=sense.gloss,
                      other_senses=sense.alternatives)
    result.update(predictor.predict(text))
    if args.json:
        print(json.dumps(result, ensure_ascii=False))
    else:
        if "synset" in result:
            print(f"sense: {result['synset']} ({result['lexname']}): {result['gloss']}")
        print(f"grasp: {result['grasp']}")
        for name, p in sorted(result["probabilities"].items(), key=lambda kv: -kv[1]):
            print(f"  {name:<15} {p:.3f}")
    return result


if __name__ == "__main__":
    run_cli(main)
