# @package _global_
# The VGN table's strict column: each held-out YCB mesh alone, true scale (protocol=strict).
defaults:
  - override /protocol: strict

scene: single
