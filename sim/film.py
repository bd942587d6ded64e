"""Pictures of executions: a round's attempts filmed from an oblique camera at each phase of the
grasp (pre-grasp, approach, close, lift), hand included, for the notebook's strips and GIFs.
The round runs through the benchmark's own loop (`sim.protocol.run_round`), so the planner sees
the benchmark's observation (the hand parked outside it)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from sim.camera import render
from sim.config import SimConfig
from sim.protocol import Recorder, run_round


def film_round(assets: dict, planner, cfg: SimConfig, kind: str, seed: int, n_objects: int = 5,
               attempts: int = 3, azimuth_deg: float = 200.0) -> list[dict]:
    """Up to `attempts` attempts of one round: each {"outcome", "object", "frames": [(phase, rgb)]}."""
    from perception.render import look_at

    cam = replace(cfg.camera, noise="none", width=320, height=240, fx=270.0, fy=270.0)
    th, phi = np.radians(55.0), np.radians(azimuth_deg)
    eye = 0.7 * np.array([np.sin(th) * np.cos(phi), np.sin(th) * np.sin(phi), np.cos(th)])
    T_film = look_at(eye, np.array([0.0, 0.0, 0.03]))
    frames: list = []
    out: list[dict] = []

    def shoot(world, hand, phase: str) -> None:
        extra = hand.meshes() if hasattr(hand, "meshes") else []
        frames.append((phase, render(world.posed_meshes() + extra, cam, T_film, np.random.default_rng(0)).rgb))

    def attempt_done(obs, grasp, row) -> None:
        out.append({"outcome": row["outcome"], "object": row.get("object"), "frames": list(frames)})
        frames.clear()

    run_round(assets, planner, cfg, kind, seed, n_objects, Recorder(None), on_attempt=attempt_done, on_phase=shoot,
              max_attempts=attempts)
    return out
