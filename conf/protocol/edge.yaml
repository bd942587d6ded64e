# @package _global_
# The Edge Grasp Network's clutter test as its code runs (HaojHuang/Edge-Grasp-Network, commit e482cb2:
# test_clutter_grasp.py and simulator/), quirks included, so that figures compare with the published Edge
# and OrbitGrasp rows. VGN's object sets and scene generation (protocol=vgn) with Edge's simulator:
sim:
  world:
    time_step: 0.0125  # simulator/btsim.py BtWorld.__init__: self.dt = 1.0 / 80.0 ...
    solver_iterations: 100  # ... self.solver_iterations = 100 (BtWorld.reset: setPhysicsEngineParameter)
  protocol:
    name: edge
    # every loaded body 0.5 kg, lateral friction 1.0, the hand's base included (btsim.py Body.from_urdf);
    # bodies above the workspace cube are kept (ClutterRemovalSim.remove_objects_outside_workspace): sim/worlds.py
    objects: edge
    hand: panda  # data/vgn_objects/panda/hand.urdf, Edge's data_robot/urdfs/panda/hand.urdf
    allow_contact: true  # test_clutter_grasp.py evaluate_grasps: execute_grasp_quick(allow_contact=True)
    approach: drive  # execute_grasp_quick: move_tcp_xyz(T_world_grasp, abort_on_contact=False)
    pregrasp_check: vacuous  # execute_grasp_quick: detect_contact() right after gripper.reset, as VGN's
    lift: vgn  # execute_grasp_quick: 10 cm back along the approach within 60 deg of straight down, else 10 cm up
    success: vgn  # check_success: a hand contact and the fingers open more than 10 % of 8 cm (no shake)
    max_attempts: null  # test_clutter_grasp.py main: the round ends on an empty view, 2 failures in a row, ...
    no_grasp_views: 3  # ... or its 3rd view without a grasp (skip_time < 3; each skip a new random view)
    packed_scale: [0.7, 0.8]  # ClutterRemovalSim.generate_packed_scene: scale = rng.uniform(0.7, 0.8)
    pile_scale: [0.8, 1.0]  # generate_pile_scene: scale = rng.uniform(0.8, 1.0)
    finger_friction: 0.75  # Gripper.reset: changeDynamics(hand, 0 and 1, lateralFriction=0.75, ...
    finger_spinning_friction: 0.05  # ... spinningFriction=0.05)
    gear_force: 30.0  # Gripper.reset: the gear constraint's change(gearRatio=-1, erp=0.1, maxForce=30)
    view: edge  # render_images: r ~ U(2, 2.5) x 0.3 m, theta ~ U(pi/4, pi/3), phi ~ U(0, pi), at (0.15, 0.15, 0.25)
  camera:
    noise: gaussian  # test_clutter_grasp.py --add_noise (default True): 0.8 mm Gaussian on the points
