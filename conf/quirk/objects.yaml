# @package _global_
# Edge's protocol with VGN's objects as VGN loads them (their URDF masses and friction, the hand's own base,
# bodies above the workspace removed) instead of every body 0.5 kg with friction 1.0.
tag: VGN's masses and friction
sim:
  protocol:
    objects: vgn
