"""One package per task (see graspkit.registry): `__init__` declares the TaskSpec,
`runner` is the training side, `predictor` runs an export."""
