# @package _global_
# Edge's protocol as its code runs, every quirk on: the ablation's reference row.
tag: "none: Edge's protocol as its code runs"
