name: grasp_glm
task: purpose
description: "the paper's 51-d Saxena cell features + one logistic regression per purpose (default)"  # one line for train.py --help
optimized_metric: eval/grasp_fpfn_mean
paper: {eval/grasp_fp_mean: 11.00, eval/grasp_fn_mean: 10.47}
smoke: [task.runner.grid_cols=32]  # the contract test's tiny run: a 32 x 24 grid (tests/test_contract.py)
contract_test: slow  # its contract fit (10+ s) runs in make test, not in make test-fast
# 51-d Saxena cell features -> one logistic regression per purpose on the 64 x 48 grid.
estimator:
  _target_: models.purpose_classical.GraspGLM
  _convert_: all
  features:
    grid_cols: ${task.runner.grid_cols}
    grid_rows: ${task.runner.grid_rows}
    cell_px: 5
    scales: [1, 2, 4]
    log_energy: true
  C: 1.0
  match_weight: 1.0  # images whose category has the purpose
  other_weight: 0.25  # images of other purposes (their own grasp region); 0 = leave out
  min_fraction: ${task.runner.min_fraction}
