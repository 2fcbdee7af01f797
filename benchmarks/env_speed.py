"""Steps per second of PlanarBiped-v0 and Box2D's BipedalWalker-v3, measured in one run.

Both envs are made with ``gymnasium.make`` (the same wrappers) and stepped with the same
uniform random actions, resetting whenever an episode ends, so resets are part of the cost.
Also prints the floor: the cost of the model's MuJoCo steps alone, in C.

    python benchmarks/env_speed.py [--steps 20000] [--repeats 3]

The last line is the ratio (PlanarBiped-v0 / BipedalWalker-v3); the target is >= 2.
"""

from __future__ import annotations

import argparse
import platform
import time

import gymnasium as gym
import mujoco
import numpy as np

import bipedal_mj  # noqa: F401  (registers PlanarBiped-v0)


def env_steps_per_second(env_id: str, actions: np.ndarray, seed: int = 0) -> float:
    env = gym.make(env_id)
    env.reset(seed=seed)
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - start
    env.close()
    return len(actions) / elapsed


def mujoco_floor(actions: np.ndarray, seed: int = 0) -> float:
    """Control steps per second if only MuJoCo's substeps ran (states from a real rollout)."""
    env = gym.make("PlanarBiped-v0").unwrapped
    physics = env.physics
    model, data = physics.model, physics.data
    kind = mujoco.mjtState.mjSTATE_FULLPHYSICS
    states = []
    env.reset(seed=seed)
    for action in actions[:2000]:
        _, _, terminated, _, _ = env.step(action)
        state = np.empty(mujoco.mj_stateSize(model, kind))
        mujoco.mj_getState(model, data, state, kind)
        states.append((state, data.ctrl.copy()))
        if terminated:
            env.reset()
    total = 0.0
    for state, ctrl in states:
        mujoco.mj_setState(model, data, state, kind)
        data.ctrl[:] = ctrl
        start = time.perf_counter()
        mujoco.mj_step(model, data, nstep=physics.frame_skip)
        total += time.perf_counter() - start
    return len(states) / total


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=3, help="best of this many runs each")
    args = parser.parse_args()
    actions = np.random.default_rng(0).uniform(-1, 1, (args.steps, 4)).astype(np.float32)
    print(f"{platform.processor() or platform.machine()}, {args.steps} random-action steps")
    results = {}
    for env_id in ("BipedalWalker-v3", "PlanarBiped-v0"):
        results[env_id] = max(env_steps_per_second(env_id, actions) for _ in range(args.repeats))
        print(f"{env_id:18s} {results[env_id]:9.0f} steps/s")
    floor = mujoco_floor(actions)
    print(f"{'MuJoCo floor':18s} {floor:9.0f} steps/s (the model's substeps alone, in C)")
    ratio = results["PlanarBiped-v0"] / results["BipedalWalker-v3"]
    print(f"ratio PlanarBiped-v0 / BipedalWalker-v3: {ratio:.2f}x")


if __name__ == "__main__":
    main()
