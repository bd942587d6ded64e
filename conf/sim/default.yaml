# The physics benchmark's world (sim/config.py reads every key; an unknown key is an error).
world:
  time_step: 0.004166666666666667  # s (1/240, as VGN)
  solver_iterations: 150  # as VGN
  workspace: 0.30  # m: the square workspace's side on the table; five true-size YCB objects fit
  table_friction: 0.6
  box_side: 0.20  # pile scenes: the drop box's inner side (m), removed once the objects rest
  drop_height: 0.20  # pile scenes: drop height above the table (m)
  settle_s: 3.0  # sim seconds at most to wait for a scene to come to rest
  rest_speed: 0.01  # m/s below which an object is at rest
objects:
  density: 400.0  # kg/m^3 of the convex decomposition's volume ...
  min_mass: 0.02  # ... clipped to [min_mass, max_mass] kg
  max_mass: 0.8
  lateral_friction: 0.8
  spinning_friction: 0.002
  rolling_friction: 0.0005
  vhacd_resolution: 100000  # voxels of PyBullet's V-HACD convex decomposition (cached in .cache/sim)
gripper:  # a floating parallel-jaw hand with the Franka hand's geometry (sim/assets/parallel_jaw.urdf)
  max_opening: 0.08  # m; meshes no such opening can hold in any direction are left out
  finger_length: 0.05  # m
  tcp_offset: 0.0834  # m from the flange to the middle of the finger pads (the grasp point)
  finger_force: 20.0  # N per finger when closing
  finger_friction: 1.0
  move_force: 300.0  # N of the constraint that moves the hand
  speed: 0.1  # m/s for the approach and the lift
camera:
  width: 640
  height: 480
  fx: 540.0  # VGN's intrinsics
  fy: 540.0
  overhead_height: 0.6  # m above the table, straight down at the workspace centre (top-down planners)
  side_theta_deg: 60.0  # GIGA's side view: pi/3 from the vertical ...
  side_radius: 0.6  # ... on a sphere of this radius (m) around the workspace centre ...
  side_azimuth_deg: null  # ... at this azimuth (null: random per view; GIGA: -90) ...
  side_target_z: 0.0  # ... looking at this height (m) over the workspace centre (GIGA: 0.05)
  edge_radius: [0.6, 0.75]  # the Edge protocol's view: r ~ U(2, 2.5) x the 0.30 m workspace ...
  edge_theta_deg: [45.0, 60.0]  # ... polar angle ~ U(pi/4, pi/3), azimuth ~ U(0, pi) ...
  edge_target_z: 0.2  # ... looking at this height (m) over the workspace centre
  edge_sigma: 0.0008  # m: the Edge protocol's Gaussian depth noise
  # auto: each view's own (overhead: calibrated, perception/render.py; side: dex, GIGA's; edge: gaussian, Edge's)
  noise: auto  # | calibrated | dex | gaussian | none
execution:  # VGN's open-loop grasp
  pregrasp: 0.05  # m back along the approach; contact there is a failure
  lift: 0.10  # m
  success_opening: 0.1  # held: the fingers stay open more than this share of max_opening
  max_failures: 2  # a round ends after this many failures in a row (protocol.max_attempts: in all)
  hold_s: 2.0  # the tool protocol: the lifted tool is held this long (sim seconds) ...
  tool_rise: 0.05  # ... and counts as lifted when its centre of mass rose this far (m)
arm:  # the scene paper's PUMA560 (the reach filter, simulate.py puma560=true)
  base_xyz: [-0.55, 0.0, -0.35]  # m: the arm's base in the world (table top z = 0, workspace centre at 0)
  base_yaw_deg: 0.0
  flange_offset: 0.05625  # m: wrist centre to tool flange
top_down:  # how the top-down planners' image grasps become executed grasps (every planner alike)
  grasp_depth: 0.005  # m below the highest point under the open fingers (tuned on train meshes)
  table_clearance: 0.005  # m kept between the fingertips and the table
  collision_check: true  # rank last the grasps whose open fingers or palm would land on the depth cloud
protocol:  # which benchmark the physics reproduces: conf/protocol/ (python simulate.py protocol=vgn)
  name: strict
  objects: ycb  # true-scale YCB meshes with V-HACD collision shapes (sim/objects.py)
  hand: parallel_jaw  # sim/assets/parallel_jaw.urdf
  allow_contact: false  # contact on the approach is a failure
  pregrasp_check: real  # collision detection runs before the pre-grasp contacts are read
  lift: up  # the hand lifts straight up
  success: lift_check  # held after the lift, and the object's lowest point lift_check above the table
  lift_check: 0.02  # m
  max_attempts: 20  # a round's attempts at most
  packed_scale: [0.7, 0.9]  # VGN's objects only: the scale each object is loaded at, packed ...
  pile_scale: [0.8, 1.0]  # ... and pile
  approach: stop  # Panda hand: the approach stops at the first contact (drive: on to the grasp pose)
  no_grasp_views: 1  # a round ends at its n-th view on which the planner finds no grasp
  finger_friction: null  # Panda hand: the fingers' lateral and spinning friction (null: the URDF's)
  finger_spinning_friction: null
  gear_force: 50.0  # N: the Panda hand's gear constraint between the fingers
  view: null  # the protocol's camera placement (null: the planner's own; simulate.py view= wins)
