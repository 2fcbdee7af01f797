"""The native vector env: ``gymnasium.make_vec("PlanarBiped-v1", num_envs=N)``.

All N walkers step together from C (``mujoco.batch``); observations, rewards and episode ends
are computed for the whole batch in one compiled pass (``bipedal_mj.kernels``). It behaves exactly
like Gymnasium's ``SyncVectorEnv`` over N ``PlanarBiped-v1`` envs with
``autoreset_mode=SAME_STEP``: a finished episode is reset in the step that ends it, the
returned observation and info are the new episode's, and the last observation and info of the
old one are in ``info["final_obs"]`` and ``info["final_info"]`` (with ``_final_obs`` /
``_final_info`` masks). ``reset(seed=s)`` seeds env i with ``s + i``. Like the single env, it
pickles and deep-copies, and the copy goes on exactly.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from bipedal_mj.constants import FPS
from bipedal_mj.observation import observation_space
from bipedal_mj.options import TaskOptions, check_int, check_reset_options, takes_task_options
from bipedal_mj.task import ACTION_SHAPE, BipedTask, TaskEnv, action_space, check_actions
from bipedal_mj.terrain import Terrain


class PlanarBipedVectorEnv(TaskEnv, VectorEnv):
    """N PlanarBiped walkers in one batch; the task's keyword arguments as ``PlanarBipedEnv``'s
    (its table of arguments, from ``hardcore`` to ``xml_file``), plus:

    Args:
        num_envs: number of walkers.
        max_episode_steps: the time limit (registration passes 1600, hardcore 2000).
        nthread: threads that step the batch; 0 uses every core, 1 steps from the caller's.
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": [], "render_fps": FPS}

    @takes_task_options
    def __init__(
        self,
        num_envs: int,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        *,
        nthread: int = 1,
        **options: Any,
    ) -> None:
        if render_mode is not None:
            raise ValueError(
                "the native vector env does not render; record with the single env "
                '(gymnasium.make("PlanarBiped-v1", render_mode="rgb_array"))'
            )
        check_int("num_envs", num_envs, low=1)
        if max_episode_steps is not None:
            check_int("max_episode_steps", max_episode_steps, low=1)
        check_int("nthread", nthread, low=0)
        self.options = TaskOptions.given(f"{type(self).__name__}.__init__", options)
        self.num_envs = num_envs
        self.max_episode_steps = max_episode_steps
        self.render_mode = None
        self.task = BipedTask(self.options, num_envs, nthread)
        self.single_observation_space = observation_space()
        self.single_action_space = action_space()
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._rngs: list[np.random.Generator] = [None] * num_envs  # type: ignore[list-item]
        self._elapsed = np.zeros(num_envs, dtype=np.int64)
        self._episodes = np.zeros(num_envs, dtype=np.int64)  # episodes begun per env
        self._episode_seed: Callable[[int, int], int] | None = None
        self._all = np.arange(num_envs)
        self._needs_reset = True

    def seed_every_episode(self, episode_seed: Callable[[int, int], int] | None) -> None:
        """Reset env i's k-th episode with ``seed=episode_seed(i, k)`` instead of continuing
        its generator, so every episode can be replayed from (i, k) alone; None turns it off.
        """
        self._episode_seed = episode_seed

    def get_state(self) -> dict:
        """An exact snapshot: ``set_state`` of it makes the env continue bit for bit."""
        if self._rngs[0] is None:
            raise gym.error.ResetNeeded("call reset() before get_state()")
        return {
            "task": self.task.get_state(),
            "rngs": [rng.bit_generator.state for rng in self._rngs],
            "elapsed": self._elapsed.copy(),
            "episodes": self._episodes.copy(),
            "needs_reset": self._needs_reset,
        }

    def set_state(self, state: dict) -> None:
        self._check_envs(state)
        self.task.set_state(state["task"])
        self._restore_episode_counts(state)
        self._elapsed = state["elapsed"].copy()
        self._needs_reset = state["needs_reset"]

    def restart_from(self, state: dict) -> np.ndarray:
        """Take a ``get_state`` snapshot's generators and episode counts, but start every env on
        its next episode: for a snapshot whose walkers no longer fit (the model changed), so
        the episode seeds go on from where the snapshot's run was. Returns the observations."""
        self._check_envs(state)
        self._restore_episode_counts(state)
        obs, _ = self._start_episodes(self._all)
        self._needs_reset = False
        return obs.copy()

    def _check_envs(self, state: dict) -> None:
        if len(state["rngs"]) != self.num_envs:
            raise ValueError(f"snapshot has {len(state['rngs'])} envs, this has {self.num_envs}")

    def _restore_episode_counts(self, state: dict) -> None:
        """The snapshot's per-env generators and episode counts."""
        self._rngs = [seeding.np_random()[0] for _ in range(self.num_envs)]
        for rng, rng_state in zip(self._rngs, state["rngs"], strict=True):
            rng.bit_generator.state = rng_state
        self._episodes = state["episodes"].copy()

    @property
    def terrains(self) -> list[Terrain | None]:
        """Each copy's course in its current episode; pass them back as
        ``reset(options={"terrain": [...]})`` to replay them (None in the list: draw one)."""
        return list(self.physics.terrains)

    def _start_episodes(self, ids: np.ndarray, push: float | None = None, terrains=None):
        """Reset envs ``ids`` onto new courses from their generators (or episode seeds)."""
        if self._episode_seed is not None:
            for i in ids:
                seed = self._episode_seed(int(i), int(self._episodes[i]))
                self._rngs[i] = seeding.np_random(seed)[0]
        self._episodes[ids] += 1
        self._elapsed[ids] = 0
        rngs = [self._rngs[i] for i in ids]
        return self.task.reset(ids, rngs, [push] * len(ids), terrains)

    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        push, terrains = check_reset_options(options, self.options.hardcore, self.num_envs)
        if seed is None or isinstance(seed, int):
            seeds = [None if seed is None else seed + i for i in range(self.num_envs)]
        else:
            if len(seed) != self.num_envs:
                raise ValueError(f"got {len(seed)} seeds for {self.num_envs} envs")
            seeds = list(seed)
        # As each env's own reset: a seed starts a new generator, None goes on with the one
        # it has (or starts one from the OS's entropy the first time).
        self._rngs = [
            seeding.np_random(s)[0] if s is not None or rng is None else rng
            for s, rng in zip(seeds, self._rngs, strict=True)
        ]
        self._episodes[:] = 0
        obs, info = self._start_episodes(self._all, push, terrains)
        self._needs_reset = False
        return obs.copy(), _masked(info, np.ones(self.num_envs, dtype=bool))

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        if self._needs_reset:
            raise gym.error.ResetNeeded("call reset() before step()")
        actions = check_actions(actions, (self.num_envs, *ACTION_SHAPE))
        obs, reward, terminated, info = self.task.step(actions)
        self._elapsed += 1
        truncated = np.zeros(self.num_envs, dtype=bool)
        if self.max_episode_steps is not None:
            truncated = self._elapsed >= self.max_episode_steps
        done = terminated | truncated
        everyone = np.ones(self.num_envs, dtype=bool)
        if not done.any():
            return obs.copy(), reward, terminated, truncated, _masked(info, everyone)
        # As SyncVectorEnv in SAME_STEP mode: the finished envs report their reset's info, so
        # keys only a step reports (the reward terms) are masked out for them.
        ids = np.flatnonzero(done)
        final_obs = np.full(self.num_envs, None, dtype=object)
        final_obs[ids] = list(obs[ids].copy())
        final_info = _masked({k: v.copy() for k, v in info.items()}, done)
        new_obs, reset_info = self._start_episodes(ids)
        obs[ids] = new_obs
        out = _masked(info, everyone)
        for key, value in reset_info.items():
            if key not in out:  # only a reset reports it (the randomized values)
                out[key] = np.zeros((self.num_envs, *value.shape[1:]), dtype=value.dtype)
                out[f"_{key}"] = np.zeros(self.num_envs, dtype=bool)
            out[key][ids] = value
            out[f"_{key}"][ids] = True
        for key in info.keys() - reset_info.keys():
            out[key][ids] = 0
            out[f"_{key}"][ids] = False
        out.update(final_obs=final_obs, _final_obs=done, final_info=final_info, _final_info=done)
        return obs.copy(), reward, terminated, truncated, out


def _masked(info: dict[str, np.ndarray], mask: np.ndarray) -> dict[str, np.ndarray]:
    """Gymnasium's vector info: each value where ``mask`` (zero elsewhere), and ``_key``."""
    out: dict[str, np.ndarray] = {}
    everyone = mask.all()
    for key, value in info.items():
        where = mask.reshape(-1, *[1] * (value.ndim - 1))  # a row per env, for (n, k) values
        out[key] = value.copy() if everyone else np.where(where, value, np.zeros_like(value))
        out[f"_{key}"] = mask.copy()
    return out
