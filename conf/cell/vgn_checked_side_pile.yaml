# @package _global_
# One cell of the VGN table: protocol=vgn_checked, pile scenes, the side view.
defaults:
  - override /protocol: vgn_checked

scene: pile
view: side
