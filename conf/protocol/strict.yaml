# @package _global_
# graspkit's own protocol: true-scale YCB test meshes, a real pre-grasp check, contact on the approach a
# failure, success only when the object's lowest point is 2 cm above the table (conf/sim/default.yaml).
sim:
  protocol:
    name: strict
