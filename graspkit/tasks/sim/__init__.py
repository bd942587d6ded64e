"""The physics benchmark's task side (no TaskSpec: it trains nothing): planner adapters over the
tasks' exports (`planners`) and the benchmark's jobs, CLI and table (`bench`)."""
