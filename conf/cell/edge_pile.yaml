# @package _global_
# One cell of the VGN table: the Edge Grasp Network's protocol as its code runs (protocol=edge, its view), pile scenes.
defaults:
  - override /protocol: edge

scene: pile
