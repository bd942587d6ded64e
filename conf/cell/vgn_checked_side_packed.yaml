# @package _global_
# One cell of the VGN table: protocol=vgn_checked, packed scenes, the side view.
defaults:
  - override /protocol: vgn_checked

scene: packed
view: side
