# @package _global_
# One cell of the VGN table: protocol=vgn, packed scenes, the edge view.
defaults:
  - override /protocol: vgn

scene: packed
view: edge
