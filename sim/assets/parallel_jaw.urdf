<?xml version="1.0"?>
<!-- A floating parallel-jaw gripper with the Franka hand's geometry (graspkit sim/gripper.py):
     palm 0.20 x 0.06 x 0.05 m, fingers 5 cm long starting 5.84 cm from the flange, 8 cm
     opening (each finger 0-4 cm). Frame: x = closing direction, z = approach (flange to fingertips).
     The grasp point (TCP) is the middle of the finger pads, 8.34 cm from the flange. -->
<robot name="parallel_jaw">
  <link name="palm">
    <inertial><origin xyz="0 0 0"/><mass value="0.8"/><inertia ixx="0.003" iyy="0.003" izz="0.003" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.025"/><geometry><box size="0.20 0.06 0.05"/></geometry></collision>
  </link>
  <link name="finger_right">
    <inertial><origin xyz="0.006 0 0.025"/><mass value="0.05"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.006 0 0.025"/><geometry><box size="0.012 0.02 0.05"/></geometry></collision>
  </link>
  <link name="finger_left">
    <inertial><origin xyz="-0.006 0 0.025"/><mass value="0.05"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="-0.006 0 0.025"/><geometry><box size="0.012 0.02 0.05"/></geometry></collision>
  </link>
  <joint name="finger_right_joint" type="prismatic">
    <parent link="palm"/><child link="finger_right"/><origin xyz="0 0 0.0584"/><axis xyz="1 0 0"/>
    <limit lower="0.0" upper="0.04" effort="100" velocity="0.2"/>
  </joint>
  <joint name="finger_left_joint" type="prismatic">
    <parent link="palm"/><child link="finger_left"/><origin xyz="0 0 0.0584"/><axis xyz="-1 0 0"/>
    <limit lower="0.0" upper="0.04" effort="100" velocity="0.2"/>
  </joint>
</robot>
