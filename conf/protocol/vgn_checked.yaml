# @package _global_
# VGN's protocol with a real pre-grasp check: collision detection runs before the hand's contacts are
# read, so a hand placed inside an object fails. Everything else as protocol=vgn.
defaults:
  - vgn

sim:
  protocol:
    name: vgn_checked
    pregrasp_check: real
