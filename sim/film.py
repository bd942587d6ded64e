"""Pictures of executions: a round's attempts filmed from an oblique camera at each phase of the
grasp (pre-grasp, approach, close, lift), hand included, for the notebook's strips and GIFs.
The planner still sees the benchmark's own observation (the hand parked outside it)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from sim.camera import camera_pose, render
from sim.config import SimConfig
from sim.gripper import Gripper
from sim.protocol import SensorInput
from sim.world import World


def film_round(assets: dict, planner, cfg: SimConfig, kind: str, seed: int, n_objects: int = 5,
               attempts: int = 3, azimuth_deg: float = 200.0) -> list[dict]:
    """Up to `attempts` attempts of one round: each {"outcome", "object", "frames": [(phase, rgb)]}."""
    world = World(cfg)
    try:
        gripper = Gripper(world)
        world.generate(kind, assets, n_objects, seed)
        rng = np.random.default_rng([seed, 7])
        cam = replace(cfg.camera, noise="none", width=320, height=240, fx=270.0, fy=270.0)
        th, phi = np.radians(55.0), np.radians(azimuth_deg)
        from perception.render import look_at

        eye = 0.7 * np.array([np.sin(th) * np.cos(phi), np.sin(th) * np.sin(phi), np.cos(th)])
        T_film = look_at(eye, np.array([0.0, 0.0, 0.03]))
        out = []
        for _ in range(attempts):
            if not world.bodies:
                break
            obs = render(world.posed_meshes(), cfg.camera, camera_pose(cfg.camera, planner.view, rng), rng)
            grasps = planner.plan(SensorInput(obs.rgb, obs.depth, obs.K, obs.T_world_camera), rng)
            if not grasps:
                break
            frames = []

            def shoot(phase: str) -> None:
                picture = render(world.posed_meshes() + gripper.meshes(), cam, T_film, np.random.default_rng(0))
                frames.append((phase, picture.rgb))

            outcome = gripper.execute(grasps[0].T_world_grasp, grasps[0].width, on_phase=shoot)
            world.settle()
            world.remove_outside()
            out.append({"outcome": outcome.cause, "object": outcome.object, "frames": frames})
        return out
    finally:
        world.close()
