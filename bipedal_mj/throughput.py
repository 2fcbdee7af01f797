"""Throughput of an env, measured the same way for ours and the alternatives.

Every measurement steps the same uniform random actions (seed 0) and resets finished episodes,
so resets are part of the cost. ``benchmarks/env_speed.py`` and the comparison report's section
5 both measure with it; it lives with the env (it times the env's own MuJoCo calls too) so that
each of them imports it from below and neither imports the other.
"""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np

SAME_STEP = {"autoreset_mode": gym.vector.AutoresetMode.SAME_STEP}
NATIVE = "vector_entry_point"


def timed_rollouts(env) -> list[float]:
    """Make ``env``'s batch add the seconds of each rollout call to the returned list's item."""
    batch = env.unwrapped.physics.batch
    rollout, in_c = batch.rollout, [0.0]

    def timed_rollout(*args, **kw):
        start = time.perf_counter()
        out = rollout(*args, **kw)
        in_c[0] += time.perf_counter() - start
        return out

    batch.rollout = timed_rollout
    return in_c


def single_env(env_id: str, steps: int, **env_kwargs) -> tuple[float, float]:
    """Env steps per second, and for a PlanarBiped id also the rate of its C calls alone."""
    env = gym.make(env_id, **env_kwargs)
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, 4)).astype(np.float32)
    # An untimed first step: one-time costs (compiled kernels loaded from numba's cache,
    # Gymnasium's checks of a first step) are not the env's speed.
    env.reset(seed=0)
    env.step(actions[0])
    env.reset(seed=0)
    in_c = timed_rollouts(env) if env_id.startswith("PlanarBiped") else [0.0]
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - start
    env.close()
    return steps / elapsed, (steps / in_c[0] if in_c[0] else float("nan"))


def envpool_env(n: int, threads: int, steps: int) -> float | str:
    """envpool's BipedalWalker-v3 (Box2D in C++), N envs on ``threads`` threads, stepped in
    lockstep as ours; or why it cannot run here."""
    try:
        import envpool
    except ImportError:
        return 'envpool is not installed (pip install -e ".[bench]")'
    envs = envpool.make_gymnasium("BipedalWalker-v3", num_envs=n, num_threads=threads, seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, (max(steps // n, 5), n, 4))
    actions = actions.astype(np.float32)
    envs.reset()
    envs.step(actions[0])  # untimed, as the others' first step
    envs.reset()
    start = time.perf_counter()
    for action in actions:
        envs.step(action)  # envpool resets finished envs on their next step
    elapsed = time.perf_counter() - start
    envs.close()
    return actions.shape[0] * n / elapsed


def vector_env(env_id: str, n: int, mode: str, kwargs: dict, steps: int) -> tuple[float, float]:
    """Env steps per second, and for the native env also the rate of its C calls alone."""
    envs = gym.make_vec(env_id, num_envs=n, vectorization_mode=mode, **kwargs)
    n = envs.num_envs
    actions = np.random.default_rng(0).uniform(-1, 1, (max(steps // n, 5), n, 4))
    actions = actions.astype(np.float32)
    envs.reset(seed=0)
    envs.step(actions[0])  # untimed, as single_env's first step
    envs.reset(seed=0)
    in_c = timed_rollouts(envs) if mode == NATIVE else [0.0]
    start = time.perf_counter()
    for action in actions:
        envs.step(action)  # SAME_STEP autoreset: finished envs reset inside the step
    elapsed = time.perf_counter() - start
    envs.close()
    total = actions.shape[0] * n
    return total / elapsed, (total / in_c[0] if in_c[0] else float("nan"))
