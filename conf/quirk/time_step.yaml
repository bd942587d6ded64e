# @package _global_
# Edge's protocol with VGN's time step and solver (1/240 s, 150 iterations) instead of Edge's 1/80 s and 100.
tag: VGN's time step
sim:
  world:
    time_step: 0.004166666666666667
    solver_iterations: 150
