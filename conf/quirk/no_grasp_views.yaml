# @package _global_
# Edge's protocol with VGN's round end: the first view without a grasp ends the round (Edge: the third).
tag: VGN's round end (one view without a grasp)
sim:
  protocol:
    no_grasp_views: 1
