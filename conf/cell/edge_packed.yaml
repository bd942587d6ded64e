# @package _global_
# One cell of the VGN table: the Edge Grasp Network's protocol as its code runs (protocol=edge, its view), packed scenes.
defaults:
  - override /protocol: edge

scene: packed
