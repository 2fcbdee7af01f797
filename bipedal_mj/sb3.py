"""Stable-Baselines3 on the native vector env: ``make_sb3_vec_env("PlanarBiped-v1", n_envs=32)``.

``PlanarBipedVecEnv`` is an SB3 ``VecEnv`` over a Gymnasium vector env in ``SAME_STEP`` autoreset
mode (``PlanarBipedVectorEnv``, all walkers stepped together from C). It returns what
``DummyVecEnv`` over the same number of ``gymnasium.make(env_id)`` envs returns, step for step on
the same seeds: observations, float32 rewards, bool dones, and a list of info dicts with SB3's
``terminal_observation`` and ``TimeLimit.truncated`` for finished episodes. Only building that
list of dicts is done per env in Python.

    from stable_baselines3 import PPO
    from bipedal_mj.sb3 import make_sb3_vec_env

    venv = make_sb3_vec_env("PlanarBiped-v1", n_envs=32, seed=0)
    PPO("MlpPolicy", venv).learn(1_000_000)

Wrap it in ``VecMonitor`` for episode returns in the logs (there are no per-env ``Monitor``s).
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.envs.registration import EnvSpec
from gymnasium.vector import AutoresetMode

from bipedal_mj.registration import DEFAULT_ID

try:
    from stable_baselines3.common.vec_env import VecEnv
    from stable_baselines3.common.vec_env.base_vec_env import (
        VecEnvIndices,
        VecEnvObs,
        VecEnvStepReturn,
    )
except ImportError as err:  # the adapter is an extra: say how to get it
    raise ImportError(
        'bipedal_mj.sb3 needs Stable-Baselines3: pip install -e ".[sb3]"'
        " (or pip install 'stable-baselines3>=2.3')"
    ) from err

__all__ = ["PlanarBipedVecEnv", "make_sb3_vec_env"]

# Gymnasium vector-info keys that are not per-step values to hand on to SB3's info dicts.
_FINAL_KEYS = ("final_obs", "_final_obs", "final_info", "_final_info")


class PlanarBipedVecEnv(VecEnv):
    """An SB3 ``VecEnv`` over a Gymnasium ``VectorEnv`` that autoresets in ``SAME_STEP`` mode.

    Args:
        vector_env: the native vector env (``gymnasium.make_vec(env_id, num_envs=n)``), or any
            Gymnasium vector env with ``metadata["autoreset_mode"] == AutoresetMode.SAME_STEP``
            and a ``Box`` observation space.
        spec: the single env's spec, reported by ``get_attr("spec")`` (SB3 code reads the id
            and time limit from it); defaults to ``vector_env.spec``.

    ``seed(s)`` then ``reset()`` seeds env i with ``s + i``, as ``DummyVecEnv`` does; later
    resets continue each env's generator. ``set_options(o)`` passes ``o`` to the next reset;
    the native env takes one set of options for all envs (e.g. ``{"push": 0.0}``).
    """

    def __init__(self, vector_env: gym.vector.VectorEnv, spec: EnvSpec | None = None) -> None:
        mode = vector_env.metadata.get("autoreset_mode")
        if mode != AutoresetMode.SAME_STEP:
            # Other modes put the reset a step later, which SB3's rollout code does not expect.
            raise ValueError(
                f"PlanarBipedVecEnv needs a vector env in SAME_STEP autoreset mode, got {mode!r}"
            )
        if not isinstance(vector_env.single_observation_space, gym.spaces.Box):
            raise TypeError(
                "PlanarBipedVecEnv supports Box observations only, got "
                f"{vector_env.single_observation_space}"
            )
        # Set before VecEnv.__init__, which reads get_attr("render_mode").
        self.vector_env = vector_env
        self.spec = spec if spec is not None else vector_env.spec
        self._actions: np.ndarray | None = None
        super().__init__(
            vector_env.num_envs,
            vector_env.single_observation_space,
            vector_env.single_action_space,
        )

    # -- stepping ------------------------------------------------------------------------------

    def reset(self) -> VecEnvObs:
        """Reset every env with the seeds from ``seed()`` and options from ``set_options()``."""
        seeds: list[int | None] | None = None
        if any(s is not None for s in self._seeds):
            seeds = list(self._seeds)
        options = self._options[0] if self._options else {}
        if any(o != options for o in self._options):
            raise ValueError(
                "PlanarBipedVecEnv resets all envs with one set of options; got different "
                f"options per env: {self._options}"
            )
        obs, info = self.vector_env.reset(seed=seeds, options=options or None)
        self.reset_infos = _split_info(info, self.num_envs)
        # As DummyVecEnv: seeds and options are used once.
        self._reset_seeds()
        self._reset_options()
        self._actions = None
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async(actions) first")
        actions, self._actions = self._actions, None
        obs, reward, terminated, truncated, info = self.vector_env.step(actions)
        dones = np.logical_or(terminated, truncated)
        n = self.num_envs
        if not dones.any():
            infos = _split_info(info, n)
        else:
            # In SAME_STEP mode ``info`` is the new episodes' reset info for the finished envs;
            # SB3 wants the last step's info there (``final_info``) and the reset's apart.
            infos = _split_info(info, n, skip=_FINAL_KEYS)
            final_infos = _split_info(info["final_info"], n)
            final_obs = info["final_obs"]
            for i in np.flatnonzero(dones):
                self.reset_infos[i] = infos[i]
                infos[i] = final_infos[i]
                infos[i]["terminal_observation"] = final_obs[i]
        # As DummyVecEnv: every info says whether the step ended the episode by the time limit.
        time_limit = np.logical_and(truncated, np.logical_not(terminated)).tolist()
        for i in range(n):
            infos[i]["TimeLimit.truncated"] = time_limit[i]
        return obs, np.asarray(reward, dtype=np.float32), dones, infos

    def close(self) -> None:
        self.vector_env.close()

    # -- attributes and methods ----------------------------------------------------------------

    def _single_attrs(self) -> dict[str, Any]:
        """What a single env would answer for ``get_wrapper_attr(name)``, same for every env."""
        return {
            "render_mode": self.vector_env.render_mode,
            "spec": self.spec,
            "observation_space": self.vector_env.single_observation_space,
            "action_space": self.vector_env.single_action_space,
            "metadata": self.vector_env.metadata,
        }

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """Attributes shared by all envs: ``render_mode``, ``spec``, ``observation_space``,
        ``action_space``, ``metadata``. Anything else raises ``AttributeError`` (so SB3's
        ``has_attr`` answers False): the envs live in one batch, not as separate objects."""
        attrs = self._single_attrs()
        if attr_name not in attrs:
            raise AttributeError(
                f"PlanarBipedVecEnv has no per-env attribute {attr_name!r} (it has "
                f"{sorted(attrs)}); the walkers share one batch: read it from .vector_env"
            )
        return [attrs[attr_name] for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError(
            f"PlanarBipedVecEnv cannot set {attr_name!r} per env: the walkers share one batch; "
            "set it on .vector_env (for all envs) instead"
        )

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs
    ) -> list[Any]:
        """Only ``get_wrapper_attr(name)`` (as ``get_attr``); other calls raise AttributeError."""
        if method_name == "get_wrapper_attr":
            return self.get_attr(*method_args, indices=indices, **method_kwargs)
        raise AttributeError(
            f"PlanarBipedVecEnv cannot call {method_name!r} per env: the walkers share one batch; "
            "call it on .vector_env (for all envs) instead"
        )

    def env_is_wrapped(
        self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None
    ) -> list[bool]:
        """Always False: there are no per-env Gymnasium wrappers (use VecEnv wrappers)."""
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        raise NotImplementedError(
            "the native vector env does not render; record with the single env "
            '(gymnasium.make(env_id, render_mode="rgb_array"))'
        )


def _split_info(info: dict[str, Any], n: int, skip: Sequence[str] = ()) -> list[dict[str, Any]]:
    """Gymnasium's vector info (arrays with ``_key`` masks) as n per-env dicts of Python values,
    each with the keys its mask sets, as a single env's ``step`` or ``reset`` info would have."""
    out: list[dict[str, Any]] = [{} for _ in range(n)]
    for key, value in info.items():
        if key.startswith("_") or key in skip:
            continue
        mask = info.get(f"_{key}")
        if isinstance(value, dict):
            values: list[Any] = _split_info(value, n)
        else:
            values = value.tolist() if isinstance(value, np.ndarray) else list(value)
        if mask is None or mask.all():
            for d, v in zip(out, values, strict=True):
                d[key] = v
        else:
            for i in np.flatnonzero(mask):
                out[i][key] = values[i]
    return out


def make_sb3_vec_env(
    env_id: str = DEFAULT_ID,
    n_envs: int = 1,
    seed: int | None = None,
    **env_kwargs: Any,
) -> PlanarBipedVecEnv:
    """The native vector env for ``env_id`` as an SB3 ``VecEnv`` of ``n_envs`` walkers.

    Args:
        env_id: a registered id with a vector entry point (``PlanarBiped-v1``,
            ``PlanarBipedHardcore-v1``).
        n_envs: number of walkers.
        seed: if given, the first ``reset()`` seeds env i with ``seed + i`` (as SB3's
            ``make_vec_env(..., seed=seed)``); later resets continue each env's generator.
        **env_kwargs: the env's keyword arguments, ``max_episode_steps`` (the time limit) and
            the native env's ``nthread``.
    """
    import bipedal_mj  # noqa: F401  (registers the ids)

    vector_env = gym.make_vec(
        env_id, num_envs=n_envs, vectorization_mode="vector_entry_point", **env_kwargs
    )
    venv = PlanarBipedVecEnv(vector_env, spec=_single_spec(env_id, env_kwargs))
    if seed is not None:
        venv.seed(seed)
    return venv


def _single_spec(env_id: str, env_kwargs: dict[str, Any]) -> EnvSpec:
    """The spec ``gymnasium.make(env_id, **env_kwargs)`` would carry (not the vector env's)."""
    spec = copy.deepcopy(gym.spec(env_id))
    kwargs = {k: v for k, v in env_kwargs.items() if k not in ("max_episode_steps", "nthread")}
    spec.kwargs = {**spec.kwargs, **kwargs}
    spec.max_episode_steps = env_kwargs.get("max_episode_steps", spec.max_episode_steps)
    return spec
