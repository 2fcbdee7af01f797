"""How much of Box2D's heuristic walk is Box2D's own 0.02 s step?

BipedalWalker-v3 advances its world in one ``b2World.Step(1/50, 180, 60)`` per action: one
symplectic Euler step of 0.02 s, its contacts, joints and motors solved by sequential impulses,
then its time-of-impact sub-step (``continuousPhysics``) for bodies that went into the ground.
PlanarBiped steps MuJoCo in substeps (v1: four of 0.005 s). This plays Gymnasium's heuristic
walker on Box2D itself with that step split into ``N`` world steps of 0.02 / N s (the same
iterations each, the same action held), and with the time-of-impact sub-step switched off, each
beside Box2D as it ships (a fresh env per seed): if Box2D's walk changes when only its step
size does, no model stepped in fine substeps can match it by its contacts, joints or landing.
The MuJoCo ids (``--mujoco``) are put beside every Box2D setting, so one can see which of them
each is closest to.

    python -m comparison.studies.box2d_steps [--ranges 0:300] [--splits 1 2 4] [--no-toi 1]
        [--mujoco]

Each line: the four statistics of the heuristic checks (Welch's t of return, distance and
speed, the two-proportion z of the fall rate), the setting minus the reference.
"""

from __future__ import annotations

import argparse
from typing import Any

import gymnasium as gym

from comparison.common import seed_range
from comparison.controllers import Episode, heuristic_episodes, run_episode
from comparison.stats import versus_box2d
from comparison.trajectories import BOX2D_ID


class SplitWorld:
    """A ``b2World`` whose ``Step`` runs as ``splits`` steps of a ``splits``-th of the time each
    (same iterations), every other attribute the world's own."""

    def __init__(self, world: Any, splits: int) -> None:
        object.__setattr__(self, "_world", world)
        object.__setattr__(self, "_splits", splits)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._world, name)

    def __setattr__(self, name: str, value: Any) -> None:
        setattr(self._world, name, value)

    def Step(self, dt: float, velocity_iterations: int, position_iterations: int) -> None:  # noqa: N802 (Box2D's name)
        for _ in range(self._splits):
            self._world.Step(dt / self._splits, velocity_iterations, position_iterations)


def box2d_walks(seeds: range, splits: int = 1, toi: bool = True) -> list[Episode]:
    """The heuristic walker on Box2D with its step split ``splits`` ways and its time-of-impact
    sub-step on or off, a fresh env per seed (its world is made before the first reset)."""
    episodes = []
    for seed in seeds:
        env = gym.make(BOX2D_ID)
        walker = env.unwrapped
        walker.world.continuousPhysics = toi
        if splits != 1:
            walker.world = SplitWorld(walker.world, splits)
        episodes.append(run_episode(env, "heuristic", seed))
        env.close()
    return episodes


def mujoco_walks(seeds: range) -> dict[str, list[Episode]]:
    import bipedal_mj  # noqa: F401  (registers the ids)
    from bipedal_mj.registration import DEFAULT_ID, V2_ID

    return {env_id: heuristic_episodes(env_id, seeds) for env_id in (DEFAULT_ID, V2_ID)}


def describe(splits: int, toi: bool) -> str:
    step = "its step whole" if splits == 1 else f"its step split {splits} ways"
    return f"Box2D, {step}" + ("" if toi else ", time-of-impact sub-step off")


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--ranges", type=seed_range, nargs="+", default=[range(0, 300)])
    parser.add_argument("--splits", type=int, nargs="+", default=[1, 2, 4])
    parser.add_argument(
        "--no-toi",
        type=int,
        nargs="*",
        default=[1],
        metavar="SPLITS",
        help="splits to run again with the time-of-impact sub-step off",
    )
    parser.add_argument("--mujoco", action="store_true", help="PlanarBiped-v1 and v2")
    args = parser.parse_args()
    if any(n < 1 for n in args.splits + args.no_toi):
        parser.error("--splits and --no-toi take counts >= 1")
    for seeds in args.ranges:
        print(f"Heuristic seeds {seeds.start}-{seeds.stop - 1}:", flush=True)
        settings = {describe(n, True): (n, True) for n in args.splits}
        settings |= {describe(n, False): (n, False) for n in args.no_toi}
        walks = {name: box2d_walks(seeds, n, toi) for name, (n, toi) in settings.items()}
        reference = walks.get(describe(1, True)) or box2d_walks(seeds)
        others = mujoco_walks(seeds) if args.mujoco else {}
        for name, episodes in walks.items():
            print(f"  {name}, against Box2D as it ships: {versus_box2d(reference, episodes)}")
        for name, episodes in others.items():
            for box2d_name, box2d in walks.items():
                print(f"  {name}, against {box2d_name}: {versus_box2d(box2d, episodes)}")
            print(flush=True)


if __name__ == "__main__":
    main()
