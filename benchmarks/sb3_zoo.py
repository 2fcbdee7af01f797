"""Stable-Baselines3's PPO with RL Zoo's BipedalWalker-v3 hyperparameters, for comparisons.

The settings are read from ``benchmarks/rl_zoo_hyperparams/ppo.yml`` (RL Zoo's own entry, which
``python -m rl_zoo3.train --conf-file`` reads too), so the benchmarks and RL Zoo train alike.
"""

from __future__ import annotations

from pathlib import Path

HYPERPARAMS = Path(__file__).resolve().parent / "rl_zoo_hyperparams" / "ppo.yml"
ZOO_ENTRY = "PlanarBiped-v1"  # RL Zoo's BipedalWalker-v3 entry under our id
# Keys of an RL Zoo entry that are not PPO's arguments.
_NOT_PPO = ("normalize", "n_envs", "n_timesteps", "policy")


def zoo_settings() -> dict:
    """RL Zoo's PPO entry for BipedalWalker-v3 (as committed for PlanarBiped-v1)."""
    import yaml

    return yaml.safe_load(HYPERPARAMS.read_text())[ZOO_ENTRY]


_SETTINGS = zoo_settings()
N_ENVS, N_STEPS = _SETTINGS["n_envs"], _SETTINGS["n_steps"]


def zoo_ppo(env_id: str, seed: int = 0, venv=None):
    """(model, vec_env): SB3 PPO as RL Zoo trains BipedalWalker-v3 (VecNormalize obs+reward),
    on ``venv`` (a VecEnv of N_ENVS envs) or, by default, SB3's DummyVecEnv of ``env_id``."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    import bipedal_mj  # noqa: F401  (registers PlanarBiped-v1)

    if venv is None:
        venv = make_vec_env(env_id, n_envs=N_ENVS, seed=seed)
    assert _SETTINGS["normalize"] is True
    venv = VecNormalize(venv, norm_obs=True, norm_reward=True)
    ppo = {k: v for k, v in _SETTINGS.items() if k not in _NOT_PPO}
    model = PPO(_SETTINGS["policy"], venv, seed=seed, verbose=0, device="cpu", **ppo)
    return model, venv
