"""Predictor results as users see them: JSON-able records (no private `_` keys) and the
probability lines predict.py prints."""

from __future__ import annotations


def public(result):
    """The result without the keys starting with `_` (masks and grids kept for drawing)."""
    if isinstance(result, list):
        return [public(r) for r in result]
    if isinstance(result, dict):
        return {k: public(v) for k, v in result.items() if not (isinstance(k, str) and k.startswith("_"))}
    return result


def probability_lines(probabilities: dict) -> list[str]:
    width = max(len(n) for n in probabilities) + 1
    return [f"  {name:<{width}} {p:.3f}" for name, p in sorted(probabilities.items(), key=lambda kv: -kv[1])]
