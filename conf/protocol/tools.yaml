# @package _global_
# Task-oriented grasping of real workshop tools (data/workshop_tools; tools.dir=PATH for another set): each
# round one tool in a seeded stable pose and one task, use or handover; the planner gets the view and the
# task's name. VGN's Panda hand with a real pre-grasp check approaches (stopping at a contact and closing
# there), closes, lifts 10 cm straight up and holds 2 s. Per attempt: lifted (the centre of mass rose 5 cm and
# the tool is still between the fingers), right part (every finger contact on the task's region), success (both).
sim:
  world:
    workspace: 0.6  # m: the hacksaw is 48 cm long
  protocol:
    name: tools
    objects: tools  # sim/worlds.py ToolObjects: the real mass, centre of mass and principal inertia of each tool
    hand: panda
    allow_contact: true  # a contact on the approach stops the hand, which closes there
    approach: stop
    pregrasp_check: real
    lift: up
    success: lift_check
    max_attempts: 1
    view: side
  camera:
    side_theta_deg: 40.0  # an oblique view of the whole tool set: 40 deg from the vertical, 0.75 m away, any azimuth
    side_radius: 0.75
    side_azimuth_deg: null
    side_target_z: 0.0
  execution:
    hold_s: 2.0
    tool_rise: 0.05
