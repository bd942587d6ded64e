"""The physics table under VGN's and Edge's protocols (python simulate.py -m experiment=sim_vgn):
every planner on VGN's packed and pile test sets under GIGA's protocol (one side view, dex noise),
VGN's physics from Edge's view, and Edge's own protocol (protocol=edge), with VGN's quirky
pre-grasp check (vgn) and a real one (vgn_checked), beside the strict single-object column and the
published rows, marked as theirs."""

from __future__ import annotations

import numpy as np

# Published GSR / DR (%) on VGN's object sets; (protocol, planner): {scene: (gsr, dr)}, source
PUBLISHED = [
    ("GIGA", "VGN", {"packed": (74.5, 79.2), "pile": (60.7, 44.0)}, "GIGA Table I"),
    ("GIGA", "GIGA-HR", {"packed": (87.9, 86.0), "pile": (69.8, 51.1)}, "GIGA Table I"),
    ("GIGA", "EquiIGD", {"packed": (97.4, 91.4), "pile": (78.6, 78.0)}, "EquiVG Table I"),
    ("Edge", "EdgeGraspNet", {"packed": (92.0, 94.8), "pile": (89.9, 92.8)}, "Edge Grasp Network Table I"),
    ("Edge", "OrbitGrasp", {"packed": (98.3, 98.8), "pile": (96.7, 97.9)}, "OrbitGrasp Table 1"),
]
# the table's column groups: (name, which jobs); the published rows sit under the group of their protocol
GROUPS = [("GIGA", lambda j: j.get("protocol") in ("vgn", "vgn_checked") and j.get("view") == "side"),
          ("VGN's physics, Edge's view", lambda j: j.get("protocol") in ("vgn", "vgn_checked") and j.get("view") == "edge"),
          ("Edge", lambda j: j.get("protocol") == "edge")]
ROW_OF = {"vgn": "vgn / edge", "edge": "vgn / edge", "vgn_checked": "vgn_checked"}  # by the pre-grasp check


def _cell(js: list[dict], key: str) -> str:
    a = 100 * np.asarray([j[key] for j in js if j.get(key) is not None], float)
    if not len(a):
        return ""
    return f"{a.mean():.1f} ± {a.std():.1f}" if len(a) > 1 else f"{a.mean():.1f}"


def vgn_table(jobs: list[dict]) -> str:
    """Markdown: a row per planner and pre-grasp check (VGN's and Edge's vacuous one, or a real one);
    per column group (GIGA's protocol, VGN's physics from Edge's view, Edge's protocol) packed and
    pile GSR / DR and the share of successes that also pass the lift check; the strict single-object
    success; then the published rows. Ablation jobs (with a tag) are left out."""
    jobs = [j for j in jobs if not j.get("tag")]
    groups = [(g, f) for g, f in GROUPS if any(f(j) for j in jobs)]
    rows = sorted({(j["planner"], ROW_OF[j["protocol"]]) for j in jobs if j.get("protocol") in ROW_OF})
    head = ["planner", "protocol"]
    for g, _ in groups:
        for scene in ("packed", "pile"):
            head += [f"{g} {scene} GSR", f"{g} {scene} DR", f"{g} {scene} lifted"]
    head.append("strict single objects")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    rounds = set()
    for planner, row in rows:
        cells = [planner, row]
        for _, member in groups:
            for scene in ("packed", "pile"):
                js = [j for j in jobs if member(j) and (j["planner"], ROW_OF.get(j.get("protocol")), j["scene"]) ==
                      (planner, row, scene)]
                rounds |= {(j.get("rounds_run"), len(js)) for j in js}
                cells += [_cell(js, "gsr"), _cell(js, "dr"), _cell(js, "lifted_share")]
        single = [j for j in jobs if j["planner"] == planner and j["scene"] == "single" and j.get("protocol", "strict") == "strict"]
        cells.append(_cell(single, "dr"))
        lines.append("| " + " | ".join(cells) + " |")
    for proto, name, figures, source in PUBLISHED:
        if not any(g == proto for g, _ in groups):
            continue
        cells = [f"{name} †", f"{proto} ({source})"]
        for g, _ in groups:
            for scene in ("packed", "pile"):
                ours = g == proto
                cells += [f"{figures[scene][0]}" if ours else "", f"{figures[scene][1]}" if ours else "", ""]
        cells.append("")
        lines.append("| " + " | ".join(cells) + " |")
    planners = sorted({p for p, _ in rows})
    speed, causes = [], []
    for planner in planners:
        js = [j for j in jobs if j["planner"] == planner and "plan_ms_median" in j]
        if js:
            p95 = [j["plan_ms_p95"] for j in js if "plan_ms_p95" in j]
            speed.append(f"{planner} {np.median([j['plan_ms_median'] for j in js]):.0f}"
                         + (f" / {np.median(p95):.0f} (p50 / p95)" if p95 else "") + " ms per plan, "
                         f"{np.median([j['exec_ms_median'] for j in js]):.0f} ms per execution")
        for protocol in ("vgn", "edge", "strict"):
            tally = {}
            for j in jobs:
                if j["planner"] == planner and j.get("protocol", "strict") == protocol:
                    for c, n in (j.get("causes") or {}).items():
                        tally[c] = tally.get(c, 0) + n
            if tally:
                causes.append(f"{planner}, {protocol}: " + ", ".join(f"{c} {n}" for c, n in sorted(tally.items(), key=lambda t: -t[1])))
    ref = [j["reference_gflops"] for j in jobs if "reference_gflops" in j]
    speed_line = (f"\nSpeed (medians over jobs, 1 process per job, 2 jobs at a time): {'; '.join(speed)}; 2048² fp32 "
                  f"matmul reference {np.median(ref):.0f} GFLOP/s on 2 threads.\n") if speed and ref else ""
    per = ", ".join(f"{r} rounds x {n} seeds" for r, n in sorted(rounds, key=str) if r)
    caption = (f"\nGSR / DR (%) mean ± std over seeds; {per or 'no rounds'} per cell, 5 objects per round; VGN's "
               "packed/test (16) and pile/test (40) object sets. **GIGA**: VGN's clutter removal with GIGA's one side view "
               "and dex noise. **VGN's physics, Edge's view**: the same physics and execution seen from the Edge Grasp "
               "Network's random view with 0.8 mm Gaussian noise. **Edge**: Edge's clutter test as its code runs "
               "(protocol=edge: 1/80 s steps, every body 0.5 kg, Edge's fingers, the approach driven through contacts, "
               "packed scale U(0.7, 0.8), three views without a grasp before a round ends, `execute_grasp_quick`, which "
               "has no shake; docs/protocols.md). Row **vgn / edge** has VGN's and Edge's pre-grasp check, which reads "
               "the contacts before collision detection runs, so a hand placed inside an object passes; **vgn_checked** "
               "runs that check. *lifted*: the share of the counted successes whose object's lowest point ended 2 cm "
               "above the table. † published figures of other systems, their numbers, not ours.\n")
    causes_line = ("\nFailures by cause (every seed, both views and scene types; strict: the single objects): "
                   + "; ".join(causes) + ".\n") if causes else ""
    return "\n".join(lines) + "\n" + caption + speed_line + causes_line


def vgn_headline(jobs: list[dict]) -> str:
    """The README's line: each planner under VGN's protocol from GIGA's side view, packed and pile
    GSR / DR, beside the strongest published rows of that protocol (theirs, marked †)."""
    parts = []
    for planner in sorted({j["planner"] for j in jobs if j.get("protocol") == "vgn" and j.get("view") == "side"}):
        cells = []
        for scene in ("packed", "pile"):
            js = [j for j in jobs if (j["planner"], j.get("protocol"), j.get("view"), j["scene"]) == (planner, "vgn", "side", scene)]
            if js:
                gsr, dr = (100 * np.mean([j[k] for j in js if j.get(k) is not None]) for k in ("gsr", "dr"))
                cells.append(f"{scene} {gsr:.1f} / {dr:.1f}")
        parts.append(f"{planner} {', '.join(cells)}")
    theirs = [f"{name}† {f['packed'][0]} / {f['packed'][1]}, {f['pile'][0]} / {f['pile'][1]}"
              for proto, name, f, _ in PUBLISHED if proto == "GIGA" and name in ("GIGA-HR", "EquiIGD")]
    return ("VGN's benchmark, GIGA's protocol (GSR / DR %, test sets): " + "; ".join(parts) +
            "; published: " + "; ".join(theirs) + ".")


def quirks_table(jobs: list[dict]) -> str:
    """Markdown: the Edge-protocol ablation (experiment=edge_quirks): per planner a row per tag (the
    reference first, then each of Edge's quirks replaced by VGN's), packed and pile GSR / DR, and the
    change of each figure against the planner's reference row (points)."""
    jobs = [j for j in jobs if j.get("tag")]
    ref_tag = next((j["tag"] for j in jobs if j["tag"].startswith("none")), None)

    def figure(planner, tag, scene, key):
        js = [j for j in jobs if (j["planner"], j["tag"], j["scene"]) == (planner, tag, scene) and j.get(key) is not None]
        return 100 * float(np.mean([j[key] for j in js])) if js else None

    head = ["planner", "Edge's protocol with", "packed GSR", "packed DR", "pile GSR", "pile DR", "Δ packed GSR / DR",
            "Δ pile GSR / DR"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for planner in sorted({j["planner"] for j in jobs}):
        tags = sorted({j["tag"] for j in jobs if j["planner"] == planner}, key=lambda t: (t != ref_tag, t))
        for tag in tags:
            cells = [planner, tag]
            for scene in ("packed", "pile"):
                cells += [f"{v:.1f}" if v is not None else "" for v in
                          (figure(planner, tag, scene, "gsr"), figure(planner, tag, scene, "dr"))]
            for scene in ("packed", "pile"):
                pairs = []
                for key in ("gsr", "dr"):
                    a, b = figure(planner, tag, scene, key), figure(planner, ref_tag, scene, key)
                    pairs.append("" if tag == ref_tag or a is None or b is None else f"{a - b:+.1f}")
                cells.append(" / ".join(pairs) if any(pairs) else "")
            lines.append("| " + " | ".join(cells) + " |")
    rounds = sorted({j.get("rounds_run") for j in jobs})
    seeds = sorted({j.get("seed") for j in jobs})
    return ("\n".join(lines) + f"\n\n{', '.join(map(str, rounds))} rounds x {len(seeds)} seed per cell on VGN's "
            "packed/test and pile/test sets, Edge's view; each row replaces one of Edge's quirks by VGN's (conf/quirk/); "
            "Δ: points against the planner's first row.\n")
