# @package _global_
# One cell of the VGN table: protocol=vgn, pile scenes, the side view.
defaults:
  - override /protocol: vgn

scene: pile
view: side
