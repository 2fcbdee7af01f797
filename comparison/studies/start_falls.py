"""Do walkers that fall at Box2D's start fall because of Box2D's first observation?

Box2D's reset returns with the knees apart (its joints not yet solved), so the first
observation a walker gets there differs from PlanarBiped-v1's (hip and knee angles by 0.3-0.75)
before Box2D's first step snaps the legs into place. This plays each walker, seed by seed, on
both engines as they are and with the other engine's first observation swapped in (the same
seed's, the physics untouched), and counts the falls in the first 100 steps. If the first
observation were the cause, Box2D with v1's first observation would stop the early falls and v1
with Box2D's would start them.

    python -m comparison.studies.start_falls RUN [RUN ...] [--seeds 1000:1050]
"""

from __future__ import annotations

import argparse
import contextlib

import gymnasium as gym
import numpy as np

import bipedal_mj  # noqa: F401 -- registers PlanarBiped
from agents.evaluate import Policy, load_policy

EARLY = 100  # steps: a fall before this is a fall at the start


def play(policy: Policy, env_id: str, seed: int, first_obs: np.ndarray | None) -> tuple[float, int]:
    """One deterministic episode; its return and the step it fell at (-1: no fall)."""
    with contextlib.closing(gym.make(env_id)) as env:
        obs, _ = env.reset(seed=seed)
        if first_obs is not None:
            obs = first_obs
        total = 0.0
        policy.reset()
        for t in range(1600):
            obs, reward, terminated, truncated, _ = env.step(policy(obs))
            total += float(reward)
            if terminated or truncated:
                # Both engines end a fall with exactly -100 (Box2D's game over), the course's
                # end with a terminated step of ordinary reward.
                return total, t if terminated and reward == -100 else -1
    return total, -1


def first_observation(env_id: str, seed: int) -> np.ndarray:
    with contextlib.closing(gym.make(env_id)) as env:
        return env.reset(seed=seed)[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="walkers: run directories, files or shipped names")
    parser.add_argument("--seeds", default="1000:1050", help="episode seeds, START:STOP")
    args = parser.parse_args()
    start, stop = (int(v) for v in args.seeds.split(":"))
    seeds = range(start, stop)
    box2d, v1 = "BipedalWalker-v3", "PlanarBiped-v1"
    conditions = {  # name: (env played, env whose first observation the walker is given)
        "v1": (v1, None),
        "v1, Box2D's first observation": (v1, box2d),
        "Box2D": (box2d, None),
        "Box2D, v1's first observation": (box2d, v1),
    }
    print(f"episode seeds {start}-{stop - 1}; deterministic walkers; falls before step {EARLY}")
    print("| walker | played on | average | falls | of them in the first 100 steps |")
    print("|---|---|---|---|---|")
    for run in args.runs:
        policy, _ = load_policy(run)
        for name, (env_id, other) in conditions.items():
            results = [
                play(policy, env_id, s, None if other is None else first_observation(other, s))
                for s in seeds
            ]
            returns = [r for r, _ in results]
            falls = [t for _, t in results if t >= 0]
            early = sum(t < EARLY for t in falls)
            print(
                f"| {run} | {name} | {np.mean(returns):.1f} | {len(falls)}/{len(seeds)} | "
                f"{early} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
