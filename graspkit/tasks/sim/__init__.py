"""The physics benchmark's task side (no TaskSpec: it trains nothing): the one planner registry with
its adapters over the tasks' exports (`planners`), the job as a library (`benchmark`, exposed as
`graspkit.sim`), its job loop (`jobs`), object sets (`object_sets`), settings, the Hydra app behind
simulate.py (`app`) and the tables (`tables`, `vgn_table`)."""
