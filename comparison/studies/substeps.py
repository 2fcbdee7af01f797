"""How many MuJoCo substeps a control step? The evidence behind PlanarBiped-v1's four.

For each substep count, the model as it is (no refit): the one-step prediction cost on the
fit's held-out sequences (``comparison.model_fit``, seeds 4-7, as ``python -m tools.fit_model``
reports it), and Gymnasium's heuristic walker against Box2D's (Box2D in a fresh env per seed)
on seed ranges: Welch's t of return, distance and speed, the two-proportion z of the fall
rate, MuJoCo minus Box2D. Four substeps were chosen on seeds 0-99; the heuristic's seeds are
now split, 0-299 for choosing and 1000-1999 for reporting (the default ranges).

    python -m comparison.studies.substeps [--substeps 3 4 5] [--ranges 0:300 1000:2000]
"""

from __future__ import annotations

import argparse

import gymnasium as gym

import bipedal_mj  # noqa: F401  (registers PlanarBiped-v1)
from comparison.common import seed_range
from comparison.controllers import box2d_in_fresh_envs, run_episode
from comparison.model_fit import TransitionResidual, read_model_values, record_box2d_runs
from comparison.sequences import HELD_OUT_SEQUENCES
from comparison.stats import versus_box2d
from comparison.trajectories import MUJOCO_ID


def held_out_cost(runs: list, frame_skip: int) -> float:
    residual = TransitionResidual(runs, frame_skip=frame_skip)
    return residual.cost(read_model_values(residual.model))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--substeps", type=int, nargs="+", default=[3, 4, 5])
    parser.add_argument(
        "--ranges",
        type=seed_range,
        nargs="+",
        default=[range(0, 300), range(1000, 2000)],
        help="seeds lo:hi",
    )
    args = parser.parse_args()
    ranges = args.ranges
    runs = record_box2d_runs(HELD_OUT_SEQUENCES, range(4, 8), 400)
    box2d = {r: box2d_in_fresh_envs(list(r)) for r in ranges}
    for frame_skip in args.substeps:
        cost = held_out_cost(runs, frame_skip)
        print(f"{frame_skip} substeps: held-out one-step cost {cost:.4f}")
        env = gym.make(MUJOCO_ID, frame_skip=frame_skip)
        for r in ranges:
            mujoco = [run_episode(env, "heuristic", seed) for seed in r]
            print(f"  seeds {r.start}-{r.stop - 1}: {versus_box2d(box2d[r], mujoco)}", flush=True)


if __name__ == "__main__":
    main()
