# Random search with early stopping: 16 draws of the two learning rates (log-uniform around
# the study's 1e-4 / 2e-4), ASHA on the mean return of the last 100 episodes, judged first
# after 500k env steps; trials in the bottom half of a rung stop there.
#
#   python -m agents sweep sweeps/lr_asha.yaml          # -> sweeps/lr_asha/
name: lr_asha
base:
  preset: study
  total_steps: 4000000
search:
  actor_lr: {loguniform: [2.0e-5, 1.0e-3]}
  critic_lr: {loguniform: [5.0e-5, 2.0e-3]}
num_samples: 16
search_seed: 0
scheduler:
  type: asha
  metric: return_mean_100
  mode: max
  grace_period: 500000
  reduction_factor: 2
resources:
  cpus_per_trial: 1
  max_concurrent: 2
