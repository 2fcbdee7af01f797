# RL Zoo (rl_zoo3 2.9.2) TQC (sb3_contrib) hyperparameters for PlanarBiped-v1 /
# PlanarBipedHardcore-v1 (and their v0 forms, the same entries): copied unchanged from rl_zoo3/hyperparams/tqc.yml's BipedalWalker-v3
# and BipedalWalkerHardcore-v3 entries ("Almost tuned" there for hardcore), renamed to our ids.
#
#   python -m rl_zoo3.train --algo tqc --env PlanarBiped-v1 --gym-packages bipedal_mj \
#       --conf-file benchmarks/rl_zoo_hyperparams/tqc.yml
PlanarBiped-v1: &normal
  n_timesteps: !!float 5e5
  policy: 'MlpPolicy'
  learning_rate: !!float 7.3e-4
  buffer_size: 300000
  batch_size: 256
  ent_coef: 'auto'
  gamma: 0.98
  tau: 0.02
  train_freq: 64
  gradient_steps: 64
  learning_starts: 10000
  use_sde: True
  policy_kwargs: "dict(log_std_init=-3, net_arch=[400, 300], use_expln=True)"

PlanarBipedHardcore-v1: &hardcore
  n_timesteps: !!float 2e6
  policy: 'MlpPolicy'
  learning_rate: lin_7.3e-4
  buffer_size: 1000000
  batch_size: 256
  ent_coef: 'auto'
  gamma: 0.99
  tau: 0.01
  train_freq: 1
  gradient_steps: 1
  learning_starts: 10000
  policy_kwargs: "dict(net_arch=[400, 300])"

PlanarBiped-v0: *normal
PlanarBipedHardcore-v0: *hardcore
