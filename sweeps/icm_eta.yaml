# How strong should the curiosity bonus be?  Our forward model predicts the standardized
# observation, whose errors are far larger than the raw observation's the study predicted
# (at eta 0.1 the bonus was 30-60 % of the env reward per step), so the study's eta = 0.1 may
# be too strong here.  Solve preset with annealed learning rates, 3M env steps, seed 0.
#
#   python -m agents sweep sweeps/icm_eta.yaml          # -> sweeps/icm_eta/
name: icm_eta
base:
  preset: solve
  algo: ppo-icm
  icm_variant: forward
  anneal_lr: true
  total_steps: 3000000
search:
  icm_eta: {grid: [0.01, 0.001]}
  seed: {grid: [0]}
resources:
  cpus_per_trial: 1
