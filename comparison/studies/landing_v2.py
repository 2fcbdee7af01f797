"""PlanarBiped-v2 (Box2D's landing, ``bipedal_mj.landing``) against PlanarBiped-v1, beside Box2D.

Five measurements, v1 and v2 (``PlanarBiped-v1`` with ``V2_KWARGS``, which is what the v2 id
registers; with ``start="reset"`` too where named) side by side:

- the one-step table: from Box2D's states of the heuristic walker's walk and ``ppo-icm``'s, each
  is put in Box2D's state (knees closed) and plays Box2D's next action; the RMS error of each of
  the 14 quantities, and of the landing leg's knee speed at its landings and elsewhere;
- the knees' gaps along v2's own heuristic walk (Box2D: 2.1 cm at landings, 0.14 cm
  elsewhere) and the start: ``reset()``'s observation against Box2D's, and the first step's
  under a zero and three uniform random actions;
- how the errors grow over ``--horizon`` steps of Box2D's actions from Box2D's states (open
  loop; windows every 5 steps): the step the one-step table stops at, and the ones after it,
  where an opened knee is closing;
- Gymnasium's heuristic walker on each against Box2D's (a fresh Box2D env per seed): Welch's t
  of return, distance and speed, the two-proportion z of the fall rate, MuJoCo minus Box2D.

    python -m comparison.studies.landing_v2 [--fit-seeds 0:6] [--ranges 0:100] [--start-seeds 0:40]
        [--parts one-step gaps start growth heuristic] [--horizon 10]
        [--variant timeconst=0.02 dampratio=1 release=1 hold=1 friction=0.707]

``--variant`` changes the mechanism's parts (``bipedal_mj.landing``'s settings) for every
v2 of the run: the knee equality's time constant and damping ratio, whether a stopped
leg's knee is released and its motor held for the rest of the step, the stop's friction.

Settings are chosen on the fit's seeds and the heuristic's seeds 0-299; a report on the test
seeds is ``--ranges 1000:2000 --start-seeds 1000:2000``.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import bipedal_mj  # noqa: F401  (registers the ids)
from bipedal_mj.registration import DEFAULT_ID, V2_ID, V2_KWARGS
from comparison.common import seed_range
from comparison.controllers import box2d_in_fresh_envs, heuristic_episodes
from comparison.model_fit import (
    STATE_SCALES,
    TransitionResidual,
    landing_summary,
    record_box2d_runs,
)
from comparison.stats import versus_box2d
from comparison.studies.policy_gap import walker_runs
from comparison.trajectories import BOX2D_ID

CANDIDATES = {
    "PlanarBiped-v1": {},
    V2_ID: dict(V2_KWARGS),
    f"{V2_ID}, start=reset": {**V2_KWARGS, "start": "reset"},
}
IDS = dict(list(CANDIDATES.items())[:2])  # the one-step table starts from Box2D's states
PARTS = ("one-step", "gaps", "start", "growth", "heuristic")
GROWTH = ("y", "angle", "angular_velocity", "vx", "vy", "knee_1_angle")


def set_variant(settings: list[str]) -> str:
    """Apply ``KEY=VALUE`` settings to ``bipedal_mj.landing`` (before any env is made) and
    describe the mechanism they leave."""
    from bipedal_mj import landing

    keys = ("timeconst", "dampratio", "release", "hold", "friction")
    values = dict(zip(keys, (*landing.KNEE_SOLREF, landing.RELEASE_KNEE, landing.HOLD_MOTOR,
                             landing.FRICTION), strict=True))  # fmt: skip
    for item in settings:
        key, _, value = item.partition("=")
        if key not in keys or not value:
            raise ValueError(f"--variant takes KEY=VALUE with KEY one of {keys}, got {item!r}")
        values[key] = float(value)
    landing.KNEE_SOLREF = (values["timeconst"], values["dampratio"])
    landing.RELEASE_KNEE, landing.HOLD_MOTOR = bool(values["release"]), bool(values["hold"])
    landing.FRICTION = values["friction"]
    return ", ".join(f"{k}={float(v):g}" for k, v in values.items())


def knee_gaps(seeds: range, steps: int = 600) -> tuple[np.ndarray, np.ndarray]:
    """v2's knee gaps along its heuristic walk: (at landings, elsewhere)."""
    from bipedal_mj.heuristic import HeuristicWalker

    at, elsewhere = [], []
    for seed in seeds:
        env = gym.make(DEFAULT_ID, **V2_KWARGS)
        obs, _ = env.reset(seed=seed)
        physics, walker = env.unwrapped.physics, HeuristicWalker()
        before = obs[[8, 13]]
        for _ in range(steps):
            obs, _, terminated, truncated, _ = env.step(walker(obs))
            gaps = physics.knee_gaps()[0]
            now = obs[[8, 13]]
            for leg in range(2):
                (at if before[leg] == 0 and now[leg] == 1 else elsewhere).append(gaps[leg])
            before = now
            if terminated or truncated:
                break
        env.close()
    return np.array(at), np.array(elsewhere)


def start_errors(seeds: range, kwargs: dict) -> tuple[np.ndarray, np.ndarray]:
    """Max |difference| of observation entries 0-13 from Box2D's: at ``reset()``, per seed, and
    after the first step, per (seed, action) for a zero and three uniform random actions."""
    rng = np.random.default_rng(0)
    at_reset, first = [], []
    for seed in seeds:
        actions = [np.zeros(4)] + [rng.uniform(-1, 1, 4) for _ in range(3)]
        for k, action in enumerate(actions):
            box2d, ours = gym.make(BOX2D_ID), gym.make(DEFAULT_ID, **kwargs)
            b, o = box2d.reset(seed=seed)[0], ours.reset(seed=seed)[0]
            if k == 0:
                at_reset.append(np.abs(b[:14] - o[:14]).max())
            action = action.astype(np.float32)
            b, o = box2d.step(action)[0], ours.step(action)[0]
            first.append(np.abs(b[:14] - o[:14]).max())
            box2d.close(), ours.close()
    return np.array(at_reset), np.array(first)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--fit-seeds", type=seed_range, default=range(0, 6), help="lo:hi (0:6)")
    parser.add_argument("--ranges", type=seed_range, nargs="*", default=[range(0, 100)])
    parser.add_argument("--start-seeds", type=seed_range, default=range(0, 40))
    parser.add_argument("--parts", nargs="+", choices=PARTS, default=list(PARTS))
    parser.add_argument("--horizon", type=int, default=10)
    parser.add_argument("--variant", nargs="*", default=[], metavar="KEY=VALUE")
    args = parser.parse_args()
    try:
        variant = set_variant(args.variant)
    except ValueError as err:
        parser.error(str(err))
    print(f"The mechanism: {variant}")
    seeds = args.fit_seeds
    runs = record_box2d_runs(("heuristic",), seeds, 600)
    runs += walker_runs("ppo-icm", range(seeds.start, seeds.start + max(1, len(seeds) // 2)), 600)
    if "one-step" in args.parts:
        one_step_table(runs, seeds)
    if "gaps" in args.parts:
        at, elsewhere = knee_gaps(seeds)
        print(f"v2's knee gaps along its heuristic walk (seeds {seeds.start}-"
              f"{seeds.stop - 1}): {100 * at.mean():.2f} cm at {len(at)} landings, "
              f"{100 * elsewhere.mean():.2f} cm elsewhere (Box2D: 2.1 and 0.14)")  # fmt: skip
    if "start" in args.parts:
        start_table(args.start_seeds)
    if "growth" in args.parts:
        growth_table(runs, seeds, args.horizon)
    if "heuristic" in args.parts:
        heuristic_table(args.ranges)


def one_step_table(runs: list, seeds: range) -> None:
    print(f"One-step errors from Box2D's states (heuristic seeds {seeds.start}-{seeds.stop - 1}, "
          f"ppo-icm on half as many), RMS in each quantity's units:")  # fmt: skip
    names = ["knee speed at landings", "elsewhere", "mean squared scaled", *STATE_SCALES]
    rows = {}
    for env_id, kwargs in IDS.items():
        residual = TransitionResidual(runs, horizon=1, stride=1, **kwargs)
        assert residual.env.spec.id == DEFAULT_ID
        errors = residual.errors_in_units()[:, 0]
        residual.env.close()
        rows[env_id] = [*landing_summary(errors, runs), *np.sqrt(np.mean(errors**2, axis=0))]
    print("| quantity | " + " | ".join(IDS) + " | v2 / v1 |")
    print("|---|" + "---|" * (len(IDS) + 1))
    v1, v2 = (np.array(rows[i]) for i in IDS)
    for k, name in enumerate(names):
        print(f"| {name} | {v1[k]:.4f} | {v2[k]:.4f} | {v2[k] / v1[k]:.3f} |")


def start_table(s: range) -> None:
    for name, kwargs in CANDIDATES.items():
        at_reset, first = start_errors(s, kwargs)
        print(f"{name}, start on seeds {s.start}-{s.stop - 1}: reset observation 0-13 within "
              f"1e-4 of Box2D's on {np.mean(at_reset <= 1e-4):.2f} of seeds (largest "
              f"{at_reset.max():.2g}); after the first step within 0.05 on "
              f"{np.mean(first <= 0.05):.2f} of (seed, action) pairs "
              f"(median {np.median(first):.3f})")  # fmt: skip


def growth_table(runs: list, seeds: range, horizon: int) -> None:
    print(f"Error growth over {horizon} steps of Box2D's actions from its states (heuristic seeds "
          f"{seeds.start}-{seeds.stop - 1} and ppo-icm, windows every 5 steps), RMS:")  # fmt: skip
    names = list(STATE_SCALES)
    print("| after step | " + " | ".join(f"{q}: v1 / v2" for q in GROWTH) + " |")
    print("|---|" + "---|" * len(GROWTH))
    rms = {}
    for env_id, kwargs in IDS.items():
        residual = TransitionResidual(runs, horizon=horizon, stride=5, **kwargs)
        rms[env_id] = np.sqrt(np.mean(residual.errors_in_units() ** 2, axis=0))
        residual.env.close()
    v1, v2 = (rms[i] for i in IDS)
    for k in sorted({0, 1, 2, 4, horizon - 1} & set(range(horizon))):
        cells = [f"{v1[k, names.index(q)]:.4f} / {v2[k, names.index(q)]:.4f}" for q in GROWTH]
        print(f"| {k + 1} | " + " | ".join(cells) + " |")


def heuristic_table(ranges: list[range]) -> None:
    for r in ranges:
        box2d = box2d_in_fresh_envs(list(r))
        for name, kwargs in CANDIDATES.items():
            episodes = heuristic_episodes(DEFAULT_ID, r, **kwargs)
            print(f"{name}, heuristic seeds {r.start}-{r.stop - 1}: "
                  f"{versus_box2d(box2d, episodes)}", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
