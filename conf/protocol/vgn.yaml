# @package _global_
# VGN / GIGA's clutter removal as their code runs it (UT-Austin-RPL/GIGA src/vgn/simulation.py and
# experiments/clutter_removal.py), quirks included, so that figures compare with the published rows:
# VGN's packed/test and pile/test URDFs scaled at load, VGN's scene generation, the Panda hand, contact on
# the approach allowed, the lift back along the approach, success = a finger contact and an open hand.
# Its pre-grasp check is vacuous: the hand's contacts are read right after it is loaded, before any
# collision detection has run, so a hand placed inside an object passes (protocol=vgn_checked runs it).
# The lift check (lowest point 2 cm up) is recorded per attempt but does not decide success here.
sim:
  protocol:
    name: vgn
    objects: vgn  # data/vgn_objects: packed/test (16) or pile/test (40) by scene type; train sets for tuning
    hand: panda  # data/vgn_objects/panda/hand.urdf, driven as VGN drives it
    allow_contact: true  # VGN's clutter_removal: the hand stops at a contact, closes and lifts
    pregrasp_check: vacuous
    lift: vgn  # 10 cm back along the approach within 60 deg of straight down, else 10 cm up
    success: vgn  # any hand contact and the fingers open more than 10 % of 8 cm after the lift
    max_attempts: null  # VGN's rounds end on an empty workspace, no grasp, or two failures in a row
  camera:
    side_azimuth_deg: -90.0  # GIGA's one side view: fixed azimuth, theta = pi/3, r = 0.6 m ...
    side_target_z: 0.05  # ... looking at (0.15, 0.15, 0.1) of VGN's frame (table top at 0.05)
