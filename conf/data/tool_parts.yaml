# Real workshop tools in seeded stable poses (physics), rendered by the tool protocol's cameras with its
# noise; per observed point its region (use, handover, neither) from the tool's labelled points.
_target_: datamodules.tool_parts.ToolPartsDataModule
task: grasp6d
description: "Workshop tools settled in physics and rendered (oblique and overhead cameras, depth noise), a region label per observed point"
name: tool_parts
tools_dir: ${paths.data_dir}/workshop_tools  # any folder in the Workshop Tools Dataset's layout
tools: null  # the tools to use (null: every tool folder)
poses: 24  # seeded stable poses per tool (seeds seed_base + pose)
views: [side, overhead]  # the cameras each pose is seen from (sim/camera.py views)
protocol: tools  # the protocol whose world, cameras and noise render the views (conf/protocol/<name>.yaml)
seed_base: 900000  # apart from the benchmark's round seeds
points: 1024  # points sampled from each cloud per training step
batch_size: 16  # clouds per batch
seed: ${seed}
num_workers: 0
jobs: 2  # processes rendering the tools (once; cached)
cache_dir: ${paths.root_dir}/.cache/tool_parts
