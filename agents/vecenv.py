"""The one place that builds vector environments, plus exact env-state save/restore.

Contract the rest of ``agents`` relies on (a native batched vector env must keep it):

* Gymnasium VectorEnv API with ``AutoresetMode.SAME_STEP``: when an episode ends, ``step``
  already returns the reset observation, and the last observation of the finished episode is
  in ``info["final_obs"]`` (mask ``info["_final_obs"]``), its step info in
  ``info["final_info"]``.
* Episode seeding: episode ``k`` of env slot ``i`` (its global episode number is
  ``g = i + k * num_envs``) starts from ``reset(seed=episode_seed(seed, g))``.  Every episode
  is thus reproducible from (seed, g) alone, independent of wall-clock and, for evaluation
  with a deterministic policy, of ``num_envs``.
* ``get_env_state`` / ``set_env_state``: an exact snapshot of every env.  For Gymnasium envs
  it is the episode counter plus the actions taken since the episode's reset; restoring
  re-resets with the episode's seed and replays those actions (at most one episode per env),
  which rebuilds the physics, the time-limit counter and the env RNG bit for bit for any
  deterministic env, with no access to the simulator's internals.
* For that, an episode must not depend on earlier episodes.  Box2D's world keeps state
  across ``reset`` (contact/broad-phase bookkeeping), so the same seed and actions diverge
  after a different history.  ``EpisodeSeeding`` therefore builds a fresh env instance for
  every episode once the old one has been stepped (about 1 ms for BipedalWalker-v3).
"""

from __future__ import annotations

import contextlib
import functools
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from agents.errors import EnvStateError, UsageError

# PlanarBiped's batched vector env (it takes ``nthread``); other envs' own vector envs do not
# seed and snapshot themselves as this module needs, so they get a SyncVectorEnv.
NATIVE_VECTOR_ENTRY_POINT = "bipedal_mj.vector:PlanarBipedVectorEnv"


def register_envs() -> None:
    """Import ``bipedal_mj`` if it is installed, so that ``PlanarBiped-v1`` is registered."""
    with contextlib.suppress(ImportError):
        import bipedal_mj  # noqa: F401


def check_env_id(env_id: str) -> gym.envs.registration.EnvSpec:
    """The env's spec, or UsageError naming the problem (unknown id)."""
    register_envs()
    try:
        return gym.spec(env_id)
    except gym.error.Error as exc:
        raise UsageError(f"unknown environment id {env_id!r}: {exc}") from None


def episode_seed(seed: int, global_episode: int) -> int:
    """Seed of one episode, derived from the run seed and the episode's global number."""
    return int(
        np.random.SeedSequence([int(seed) & 0xFFFFFFFF, int(global_episode)]).generate_state(1)[0]
    )


class EpisodeSeeding(gym.Wrapper):
    """Seeds every episode from (base seed, global episode number) and logs its actions.

    ``slot`` and ``stride`` are set by ``make_vector_env`` (env index, number of envs).
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.slot = 0
        self.stride = 1
        self.base_seed = 0
        self.episode = -1  # per-slot episode counter k; -1 before the first reset
        self._actions: list[np.ndarray] = []
        self.replay_request: dict[str, Any] | None = None
        self._stepped = False

    def _fresh_env(self) -> None:
        # A new instance, so the episode cannot depend on the previous ones (see module doc).
        if self._stepped:
            spec = self.env.spec
            self.env.close()
            self.env = gym.make(spec, disable_env_checker=True)
            self._stepped = False

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if seed is not None:  # explicit seed = start of a run: (re)set the base seed
            self.base_seed = int(seed)
            self.episode = -1
        self.episode += 1
        self._actions = []
        self._fresh_env()
        g = self.slot + self.episode * self.stride
        return self.env.reset(seed=episode_seed(self.base_seed, g), options=options)

    def step(self, action):
        self._actions.append(np.array(action, dtype=np.float32, copy=True))
        self._stepped = True
        return self.env.step(action)

    def get_replay_state(self) -> dict[str, Any]:
        """Episode counter and this episode's actions so far."""
        act_dim = int(np.prod(self.action_space.shape))
        actions = np.array(self._actions, np.float32).reshape(len(self._actions), act_dim)
        return {"base_seed": self.base_seed, "episode": self.episode, "actions": actions}

    def apply_replay(self) -> np.ndarray:
        """Restore ``self.replay_request`` (set per env via ``set_attr``); returns the obs."""
        state, self.replay_request = self.replay_request, None
        self.base_seed = int(state["base_seed"])
        self.episode = int(state["episode"])
        g = self.slot + self.episode * self.stride
        self._fresh_env()
        obs, _ = self.env.reset(seed=episode_seed(self.base_seed, g))
        self._actions = []
        shape = self.action_space.shape
        for action in np.asarray(state["actions"], np.float32):
            action = action.reshape(shape)
            self._actions.append(action.copy())
            obs, _, terminated, truncated, _ = self.env.step(action)
            self._stepped = True
            if terminated or truncated:
                raise RuntimeError("replayed episode ended early: the env is not deterministic")
        return obs


def _slot_episode_seed(base: int, num_envs: int, slot: int, k: int) -> int:
    """Seed of slot ``slot``'s ``k``-th episode: episode ``slot + k * num_envs`` of the run
    (a module-level function, so the vector env that holds it pickles)."""
    return episode_seed(base, slot + k * num_envs)


def make_vector_env(
    env_id: str,
    num_envs: int,
    seed: int,
    env_threads: int = 1,
    env_kwargs: dict[str, Any] | None = None,
) -> gym.vector.VectorEnv:
    """Vector env with SAME_STEP autoreset and per-episode seeding (see module doc).

    An env registered with its own batched vector env (PlanarBiped-v1's steps every copy from
    C, on ``env_threads`` threads) gets that one, which seeds episodes and snapshots itself
    exactly; any other a SyncVectorEnv of ``EpisodeSeeding``-wrapped copies. The first
    ``reset()`` uses ``seed``. ``env_kwargs`` go to every copy; where the env cannot be made
    with them, a UsageError gives its reason.
    """
    spec = check_env_id(env_id)
    try:
        return _make_vector_env(spec, num_envs, int(seed), env_threads, env_kwargs or {})
    except (TypeError, ValueError) as err:
        if not env_kwargs:
            raise
        raise UsageError(f"cannot make {env_id} with env_kwargs {env_kwargs!r}: {err}") from None


def _make_vector_env(
    spec: gym.envs.registration.EnvSpec,
    num_envs: int,
    seed: int,
    env_threads: int,
    env_kwargs: dict[str, Any],
) -> gym.vector.VectorEnv:
    env_id = spec.id
    if spec.vector_entry_point == NATIVE_VECTOR_ENTRY_POINT:
        envs = gym.make_vec(
            env_id, num_envs=num_envs, vectorization_mode="vector_entry_point",
            nthread=env_threads, **env_kwargs,
        )  # fmt: skip
        base = int(seed)
        envs.unwrapped.seed_every_episode(functools.partial(_slot_episode_seed, base, num_envs))
        envs.action_space.seed(base)
        return envs
    envs = gym.make_vec(
        env_id,
        num_envs=num_envs,
        vectorization_mode="sync",
        vector_kwargs={"autoreset_mode": gym.vector.AutoresetMode.SAME_STEP},
        wrappers=[EpisodeSeeding],
        **env_kwargs,
    )
    envs.set_attr("slot", list(range(num_envs)))
    envs.set_attr("stride", num_envs)
    envs.set_attr("base_seed", int(seed))
    envs.action_space.seed(int(seed))
    return envs


def check_spaces(envs: gym.vector.VectorEnv) -> tuple[int, int]:
    """(obs_dim, act_dim); UsageError unless observations and actions are 1-D boxes."""
    obs_space, act_space = envs.single_observation_space, envs.single_action_space
    if not (isinstance(obs_space, gym.spaces.Box) and len(obs_space.shape) == 1):
        raise UsageError(f"need a 1-D Box observation space, got {obs_space}")
    if not (isinstance(act_space, gym.spaces.Box) and len(act_space.shape) == 1):
        raise UsageError(f"need a 1-D Box action space, got {act_space}")
    return int(obs_space.shape[0]), int(act_space.shape[0])


def get_env_state(envs: gym.vector.VectorEnv) -> Any:
    """Snapshot of the envs (see module doc), as tensors that ``torch.load`` reads safely."""
    native = envs.unwrapped
    if hasattr(native, "get_state"):
        return _to_tensors({"native": native.get_state()})
    return _to_tensors(list(envs.call("get_replay_state")))


def set_env_state(envs: gym.vector.VectorEnv, states: Any) -> np.ndarray:
    """Restore a ``get_env_state`` snapshot; returns the current observations (num_envs, d)."""
    states = _to_arrays(states)
    native = envs.unwrapped
    if isinstance(states, dict) and "native" in states:
        if not hasattr(native, "set_state"):
            raise EnvStateError("the snapshot is of a native vector env, these envs are not one")
        try:
            native.set_state(states["native"])
        except ValueError as err:
            raise EnvStateError(str(err)) from err
        return native.task.last_obs.copy()
    if len(states) != envs.num_envs:
        raise EnvStateError(f"snapshot has {len(states)} envs, vector env has {envs.num_envs}")
    envs.set_attr("replay_request", list(states))
    return np.stack(envs.call("apply_replay")).astype(np.float32)


def restart_env_episodes(envs: gym.vector.VectorEnv, states: Any) -> np.ndarray:
    """For a snapshot ``set_env_state`` refused: new episodes in every env, numbered on from the
    snapshot's where the envs keep count (the native env), else a plain reset. Returns the
    observations."""
    states = _to_arrays(states)
    native = envs.unwrapped
    if isinstance(states, dict) and "native" in states and hasattr(native, "restart_from"):
        return native.restart_from(states["native"])
    obs, _ = envs.reset()
    return np.asarray(obs, np.float32)


def resume_env_episodes(
    envs: gym.vector.VectorEnv, states: Any, saved_obs: np.ndarray, say: Callable[[str], None]
) -> tuple[np.ndarray, bool]:
    """The envs back in a run's saved episodes (``set_env_state``): their observations, and
    whether the episodes start anew instead, where the envs refuse the snapshot (the learner
    goes on as saved; only the episodes under way are lost). ``say`` warns of either loss:
    new episodes, or a replay that did not reach ``saved_obs``, the latest saved observations."""
    try:
        obs = set_env_state(envs, states)
    except EnvStateError as err:
        say(f"warning: the envs cannot resume their episodes ({err}); they start anew")
        return restart_env_episodes(envs, states), True
    if not np.array_equal(obs, saved_obs):
        say(
            "warning: the envs did not replay to the saved state (not deterministic?);"
            " the resumed run will not match an uninterrupted one exactly"
        )
    return obs, False


def _to_tensors(obj: Any) -> Any:
    """numpy arrays inside dicts, lists and tuples as torch tensors (``weights_only`` loads)."""
    import torch

    if isinstance(obj, np.ndarray):
        return torch.from_numpy(np.ascontiguousarray(obj))
    if isinstance(obj, dict):
        return {key: _to_tensors(value) for key, value in obj.items()}
    if isinstance(obj, list | tuple):
        return type(obj)(_to_tensors(value) for value in obj)
    return obj


def _to_arrays(obj: Any) -> Any:
    """The inverse of ``_to_tensors``."""
    import torch

    if isinstance(obj, torch.Tensor):
        return obj.numpy()
    if isinstance(obj, dict):
        return {key: _to_arrays(value) for key, value in obj.items()}
    if isinstance(obj, list | tuple):
        return type(obj)(_to_arrays(value) for value in obj)
    return obj


def fell(info: dict[str, Any], i: int, reward: float, terminated: bool) -> bool:
    """Did env ``i``'s finished episode end in a fall?

    Uses the env's ``info["fallen"]`` from the final step when it reports one
    (PlanarBiped-v1); BipedalWalker-v3 does not, there a fall is the -100 terminal reward.
    """
    final_info = info.get("final_info", {})
    if "fallen" in final_info and final_info.get("_fallen", np.ones(i + 1, bool))[i]:
        return bool(final_info["fallen"][i])
    return fell_by_reward(reward, terminated)


def fell_by_reward(reward: float, terminated: bool) -> bool:
    """For an env whose info says nothing of a fall (Box2D's): the -100 terminal reward."""
    return bool(terminated and reward <= -100)
