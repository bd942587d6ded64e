"""The physics layer (PyBullet), beside perception/: worlds of real YCB meshes, a floating
parallel-jaw gripper, the rendered RGB-D camera and the VGN/GIGA clutter-removal protocol.
It knows nothing of tasks or exports: planners come in through `sim.protocol.Planner`."""
