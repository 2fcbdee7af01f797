# A sweep in well under a minute on 2 cores: 2 seeds x 4096 env steps with small batches.
# Checks the set-up (Ray, run folders, summary, chart); the numbers mean nothing.
#
#   python -m agents sweep sweeps/smoke.yaml            # -> sweeps/smoke/
name: smoke
base:
  preset: study
  total_steps: 4096
  num_envs: 2
  batch_size: 512
  minibatch_size: 256
  update_epochs: 2
  checkpoint_every: 0
search:
  seed: {grid: [0, 1]}
resources:
  cpus_per_trial: 1
