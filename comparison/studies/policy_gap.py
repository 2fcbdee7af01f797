"""What a walker trained on PlanarBiped leans on that Box2D does not give it.

Two measurements along a walker's own walk on Box2D's BipedalWalker-v3 (its deterministic
policy, from the aligned start of each seed):

* **One-step errors by contact phase.** From every Box2D state, PlanarBiped-v1 is put into that
  state and plays Box2D's next action; the RMS error of each quantity, split by which lower legs
  Box2D flags on the ground when the step begins. A gait that spends its time where the model
  errs most (a phase, a quantity) is one that the model lets it exploit.
* **Falls replayed.** For every Box2D episode that ends in a fall, PlanarBiped-v1 starts in
  Box2D's state ``lead`` steps before the fall and the same walker drives it from there (closed
  loop): does it fall too? If MuJoCo's walker walks on where Box2D's fell, the difference lies in
  those ``lead`` steps. The same replay from moments of Box2D's walk that were not followed by a
  fall is the control (how often a replay falls by itself).

    python -m comparison.studies.policy_gap heuristic ppo ppo-icm [--seeds 20] [--steps 800]
        [--json out.json]

The replay's first observation takes Box2D's contact flags; from then on the flags are
PlanarBiped's own, whose listener starts with no memory of the replayed moment's contacts.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable

import gymnasium as gym
import numpy as np

from comparison.model_fit import (
    STATE_SCALES,
    Box2DRun,
    TransitionResidual,
    knee_errors_at_landings,
    record_box2d_runs,
)
from comparison.trajectories import MUJOCO_ID

PHASES = ("no foot", "one foot", "both feet")  # lower legs on the ground as a step begins
LEADS = (10, 25, 50, 100)  # steps before a Box2D fall that a replay starts from
REPLAY_AFTER = 50  # steps a replay runs past the moment Box2D fell


def walker_policy(walker: str) -> Callable[[], Callable[[np.ndarray], np.ndarray]]:
    """A factory of ``walker``'s deterministic policy (a shipped name, run dir or file, or
    ``heuristic``: Gymnasium's scripted walker, for comparison)."""
    if walker == "heuristic":
        from bipedal_mj.heuristic import HeuristicWalker

        return HeuristicWalker
    from agents.evaluate import load_policy

    policy, _ = load_policy(walker)

    def for_one_episode() -> Callable[[np.ndarray], np.ndarray]:
        policy.reset()
        return lambda obs: policy(obs[None])[0]

    return for_one_episode


def walker_runs(walker: str, seeds: range, steps: int) -> list[Box2DRun]:
    """``walker`` on Box2D from the aligned start of each seed, up to ``steps`` steps."""
    return record_box2d_runs((walker,), seeds, steps, walkers={walker: walker_policy(walker)})


def one_step_by_phase(runs: list[Box2DRun]) -> dict[str, dict[str, float]]:
    """Per contact phase: its share of the steps, and each quantity's one-step RMS error."""
    residual = TransitionResidual(runs, horizon=1, stride=1)
    errors = residual.errors_in_units()[:, 0]
    residual.env.close()
    feet = np.concatenate([run.leg_contacts[: len(run.actions)].sum(axis=1) for run in runs])
    landing, other = knee_errors_at_landings(errors, runs)
    rms = lambda a: float(np.sqrt(np.mean(a**2))) if len(a) else float("nan")  # noqa: E731
    out = {}
    for k, phase in enumerate(PHASES):
        rows = errors[feet == k]
        row = {"share": float(len(rows) / len(errors))}
        if len(rows):
            row |= {n: rms(rows[:, i]) for i, n in enumerate(STATE_SCALES)}
        out[phase] = row
    out["landings"] = {
        "per_100_steps": float(100 * len(landing) / len(errors)),
        "knee_speed": rms(landing),
        "knee_speed_elsewhere": rms(other),
    }
    return out


def replay_falls(
    walker: str, runs: list[Box2DRun], leads: tuple[int, ...] = LEADS
) -> dict[str, dict[str, int]]:
    """Per lead: how many replays from before Box2D's falls (and from control moments of runs
    that did not fall there) fell on PlanarBiped-v1 within ``lead + REPLAY_AFTER`` steps."""
    from bipedal_mj.observation import observe

    make_policy = walker_policy(walker)
    env = gym.make(MUJOCO_ID).unwrapped
    physics = env.physics
    rng = np.random.default_rng(0)

    def falls_from(run: Box2DRun, t0: int, steps: int) -> bool:
        env.reset(seed=run.seed)  # the same course
        physics.qpos[0], physics.qvel[0] = run.qpos[t0], run.qvel[t0]
        physics.batch.forward()
        flags = run.leg_contacts[t0][None].astype(bool)
        obs = observe(physics.readings(), flags, physics.lidar())[0]
        policy = make_policy()  # a walker with memory starts its stack at the replay's start
        for _ in range(steps):
            obs, _, terminated, _, info = env.step(policy(obs))
            if terminated:
                return bool(info["fallen"])
        return False

    out = {}
    for lead in leads:
        row = {"box2d_falls": 0, "replays_fell": 0, "controls": 0, "controls_fell": 0}
        for run in runs:
            end = len(run.actions)
            if run.fell and end > lead:
                row["box2d_falls"] += 1
                row["replays_fell"] += falls_from(run, end - lead, lead + REPLAY_AFTER)
            # A control moment: Box2D walked on for at least lead + REPLAY_AFTER steps after it.
            last = end - lead - REPLAY_AFTER - (25 if run.fell else 0)
            if last > 50:
                row["controls"] += 1
                t0 = int(rng.integers(50, last))
                row["controls_fell"] += falls_from(run, t0, lead + REPLAY_AFTER)
        out[str(lead)] = row
    env.close()
    return out


def gait(runs: list[Box2DRun]) -> dict[str, float]:
    """Means over every Box2D step: hull angle, knee angles, lower legs' ground shares."""
    readings = np.concatenate([run.readings for run in runs])
    legs = np.concatenate([run.leg_contacts for run in runs])
    names = list(STATE_SCALES)
    return {
        "hull_angle": float(readings[:, names.index("angle")].mean()),
        "vx": float(readings[:, names.index("vx")].mean()),
        "knee_1_angle": float(readings[:, names.index("knee_1_angle")].mean()),
        "knee_2_angle": float(readings[:, names.index("knee_2_angle")].mean()),
        "leg_1_down": float(legs[:, 0].mean()),
        "leg_2_down": float(legs[:, 1].mean()),
        "falls": sum(run.fell for run in runs),
        "runs": len(runs),
    }


def study(walker: str, seeds: range, steps: int) -> dict:
    runs = walker_runs(walker, seeds, steps)
    return {
        "walker": walker,
        "seeds": [seeds.start, seeds.stop],
        "steps": steps,
        "gait": gait(runs),
        "one_step_by_phase": one_step_by_phase(runs),
        "fall_replays": replay_falls(walker, runs),
    }


def markdown(results: list[dict]) -> str:
    """The tables of ``study`` results, walkers side by side."""
    walkers = [r["walker"] for r in results]
    lines = ["| on Box2D | " + " | ".join(walkers) + " |", "|---" * (len(walkers) + 1) + "|"]
    for key in ("hull_angle", "vx", "knee_1_angle", "knee_2_angle", "leg_1_down", "leg_2_down"):
        lines.append(f"| {key} | " + " | ".join(f"{r['gait'][key]:.3f}" for r in results) + " |")
    falls = " | ".join(f"{r['gait']['falls']} of {r['gait']['runs']}" for r in results)
    lines.append(f"| falls | {falls} |")
    lines += ["", "| contact phase: share of steps, one-step RMS error | " + " | ".join(walkers)]
    lines[-1] += " |"
    lines.append("|---" * (len(walkers) + 1) + "|")
    for phase in PHASES:
        for key in ("share", "angular_velocity", "vx", "vy", "knee_1_speed", "knee_2_speed"):
            cells = [r["one_step_by_phase"][phase].get(key, float("nan")) for r in results]
            lines.append(f"| {phase}: {key} | " + " | ".join(f"{c:.3f}" for c in cells) + " |")
    for key in ("per_100_steps", "knee_speed", "knee_speed_elsewhere"):
        cells = [r["one_step_by_phase"]["landings"][key] for r in results]
        lines.append(f"| landings: {key} | " + " | ".join(f"{c:.3f}" for c in cells) + " |")
    lines += ["", "| replay on PlanarBiped-v1 from Box2D's state | " + " | ".join(walkers) + " |"]
    lines.append("|---" * (len(walkers) + 1) + "|")
    for lead in map(str, LEADS):
        cells = []
        for r in results:
            row = r["fall_replays"][lead]
            cells.append(
                f"{row['replays_fell']} of {row['box2d_falls']} fall "
                f"(controls: {row['controls_fell']} of {row['controls']})"
            )
        lines.append(f"| {lead} steps before a Box2D fall | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    from agents.config_flags import positive_int
    from agents.errors import CheckpointError
    from comparison.common import BOX2D_MISSING, box2d_available

    parser = argparse.ArgumentParser(
        prog="python -m comparison.studies.policy_gap",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "walkers", nargs="+", help="shipped names, run dirs, checkpoint files or 'heuristic'"
    )
    parser.add_argument("--seeds", type=positive_int, default=20, help="courses per walker (20)")
    parser.add_argument("--steps", type=positive_int, default=800, help="longest run (800)")
    parser.add_argument("--json", help="also write the results here")
    args = parser.parse_args(argv)
    if not box2d_available():
        parser.error(BOX2D_MISSING)
    for walker in args.walkers:  # every name checked before the first study starts
        try:
            walker_policy(walker)
        except CheckpointError as err:
            parser.error(str(err))
    results = [study(w, range(args.seeds), args.steps) for w in args.walkers]
    print(markdown(results))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
