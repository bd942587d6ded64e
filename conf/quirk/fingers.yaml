# @package _global_
# Edge's protocol with VGN's fingers (the URDF's friction, a 50 N gear constraint) instead of 0.75 / 0.05 and 30 N.
tag: VGN's fingers
sim:
  protocol:
    finger_friction: null
    finger_spinning_friction: null
    gear_force: 50.0
