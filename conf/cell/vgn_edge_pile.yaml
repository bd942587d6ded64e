# @package _global_
# One cell of the VGN table: protocol=vgn, pile scenes, the edge view.
defaults:
  - override /protocol: vgn

scene: pile
view: edge
