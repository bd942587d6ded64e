# The physics benchmark, one job: python simulate.py planner=highest scene=pile rounds=10 seed=0
# VGN's benchmark, one job: python simulate.py planner=antipodal protocol=vgn scene=packed view=side rounds=20 seed=0
# The tables: python simulate.py -m experiment=sim_vgn (VGN's protocols), -m experiment=sim_grasp (strict)
defaults:
  - _self_
  - sim: default
  - protocol: strict  # strict | vgn | vgn_checked | edge (conf/protocol/)
  - paths: default
  - hydra: sim
  - cell: null  # one cell of the VGN table (protocol, scene, view): experiment=sim_vgn sweeps them
  - quirk: null  # one of Edge's quirks replaced by VGN's (conf/quirk/): experiment=edge_quirks sweeps them
  - experiment: null

# highest | random | antipodal | a key of `planners` | an export folder (scene or grasp2d) | an import path
# (my_pkg.my_module:MyPlanner, any sim.protocol.Planner) | a planner config with _target_
planner: highest
# the exports the table runs (make sim-exports trains them)
planners:
  scene: ${paths.log_dir}/sim_exports/scene_bovw/export
  ggcnn2: ${paths.log_dir}/sim_exports/ggcnn2/export
  grconvnet: ${paths.log_dir}/sim_exports/grconvnet/export
  grasp_unet: ${paths.log_dir}/sim_exports/grasp_unet/export
  grasp_unet_sim: ${paths.log_dir}/sim_exports/grasp_unet_sim/export  # trained on grasps labelled by physics (data=sim_grasps)
  ggcnn2_sim: ${paths.log_dir}/sim_exports/ggcnn2_sim/export  # the same labels
  grconvnet_sim: ${paths.log_dir}/sim_exports/grconvnet_sim/export  # the same labels
  grasp_unet_simpre: ${paths.log_dir}/sim_exports/grasp_unet_simpre/export  # RGB sim pre-training, then Cornell
  random_x8: random:8  # 8 random grasps, the first the collision check clears: sampling, nothing learned
  vgn: ${paths.data_dir}/grasp6d/export  # the volumetric grasp net, trained (python train.py experiment=paper_grasp6d; data/grasp6d/PROVENANCE.md)
  scorer: ${paths.data_dir}/grasp6d/scorer_export  # the learned grasp scorer over sampled candidates (python train.py experiment=grasp6d_scorer)
  tool_parts: ${paths.log_dir}/tool_parts/export  # the tool part model and its fold nets (python train.py experiment=tool_parts)
  tool_purpose: ${paths.log_dir}/tool_purpose/export  # seed 000's purpose maps on UMD (python train.py experiment=tool_purpose)
# a grasp6d export's grasp selection for this run (perception.grasp6d.DecodeConfig fields, e.g. +decode.threshold=0.8;
# a scorer export's planner settings: +decode.threshold=0.6 +decode.rule=strict); else its model.json's
decode: {}
scene: pile  # pile | packed | single (each mesh alone, `poses` random poses, one attempt each)
rounds: 10  # rounds of clutter removal (pile, packed)
objects: 5  # objects per round
poses: 20  # single: random poses per mesh
seed: 0  # round r of seed s is scene s * 100000 + r
meshes: test  # test: the held-out meshes or VGN's test sets (the reported tables); train: anything tuned
meshes_dir: ${paths.data_dir}/ycb_meshes
tools:
  dir: ${paths.data_dir}/workshop_tools  # protocol=tools: any folder of tool folders in the Workshop Tools layout
test_every: 4  # every 4th YCB family is a test family (perception.clutter.mesh_split)
view: null  # camera placement: null = the planner's | overhead | side (GIGA's under protocol=vgn) | edge
puma560: false  # true: execute only the grasps the PUMA560 (sim.arm) can reach
pictures: true  # a JPEG of each observation with the chosen grasp (attempts/)
tag: null  # a label recorded in metrics.json (an ablation's name; conf/quirk/ sets it)
# mode labels: instead of a benchmark job, shards first .. first + shards - 1 of a grasp-label
# folder (sim/labels.py; experiment=sim_labels spreads the shards over jobs or machines)
# mode labels6d: shards of 6-DoF grasp labels on VGN's train sets (sim/labels6d.py, VGN's recipe)
mode: benchmark  # benchmark | labels | labels6d
labels:
  folder: ${paths.log_dir}/sim_labels
  first: 0
  shards: 10
  jobs: 2  # joblib processes per job
  seed: 0
  settings: {}  # sim.labels.LabelConfig fields, e.g. {candidates: 16}
  only: null  # a list of train meshes (null: all of them)
labels6d:
  folder: ${paths.data_dir}/grasp6d/labels  # small records, committed (the TSDFs are rebuilt from them)
  first: 0
  shards: 10  # 4 scenes, about 190 executed grasps each
  jobs: 2  # joblib processes per job
  seed: 0
  settings: {}  # sim.labels6d.Labels6DConfig fields, e.g. {candidates: 32}
