# @package _global_
# Edge's protocol with VGN's packed scale U(0.7, 0.9) instead of U(0.7, 0.8).
tag: VGN's packed scale
sim:
  protocol:
    packed_scale: [0.7, 0.9]
