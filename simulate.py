"""The physics benchmark (graspkit/tasks/sim/app.py; `graspkit sim` is the same app).

    python simulate.py planner=highest scene=pile rounds=10 seed=0
    python simulate.py planner=antipodal protocol=vgn scene=packed view=side rounds=20 seed=0
    python simulate.py -m experiment=sim_vgn            # VGN's table (sim_readme.md)
    python simulate.py mode=labels labels.shards=30     # grasp labels from physics (data=sim_grasps)
"""

from graspkit.tasks.sim.app import main

if __name__ == "__main__":
    main()
