"""Fit the walker's unreadable parameters to Box2D trajectories with ``mujoco.sysid``.

Box2D's source gives the shapes, masses, friction and motor law, but not the numbers MuJoCo
needs in their place: how stiff and damped contacts and joint limits are (Box2D's are rigid,
solved by iteration), the contact margin that stands in for Box2D's polygon skin, joint
armature and damping, and the velocity servo's gain. This script finds them by system
identification: both walkers play the same open-loop action sequences from the same start
(``bipedal_mj.compare.sequences``, ``bipedal_mj.compare.trajectories``), and
``mujoco.sysid.optimize`` (MuJoCo's bounded Levenberg-Marquardt) minimizes the normalized
tracking error over the first second. It fits on ``FIT_SEQUENCES`` and reports the error on the
held-out ``HELD_OUT_SEQUENCES`` before and after.

The rollouts go through ``PlanarBiped-v0`` itself rather than ``mujoco.sysid``'s default
``mj_rollout``, because the Box2D motor law rewrites each actuator's torque limit every control
step and the terrain tiles move with the walker; the candidate parameters are written into the
env's compiled model in place.

    pip install "mujoco[sysid]"
    python scripts/fit_model.py [--seeds 4] [--steps 50] [--iters 20] [--write]

``--write`` puts the fitted values into ``envs/planar_biped.xml`` (targeted attribute edits) only
if they lower the held-out error *and* keep Box2D's heuristic walker's fall rate on
PlanarBiped-v0 within Box2D's 95% interval (seeds 0-19) and no further from Box2D's rate than
before (+0.05): a fit that tracks open-loop motion
better but changes how the closed-loop walker fares is not an improvement for this env.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import bipedal_mj  # noqa: F401  (registers PlanarBiped-v0)
from bipedal_mj.compare.model_fit import (
    KNOBS,
    Residual,
    box2d_trajectories,
    read_model_values,
    write_xml,
)
from bipedal_mj.compare.sequences import FIT_SEQUENCES, HELD_OUT_SEQUENCES
from bipedal_mj.model import model_path


def heuristic_fall_rates(fitted: dict[str, float], seeds: range = range(20)) -> dict:
    """Fall rate of Box2D's heuristic walker: Box2D, MuJoCo now, MuJoCo with the fit."""
    import gymnasium as gym

    from bipedal_mj.compare.controllers import run_episode
    from bipedal_mj.compare.model_fit import apply_to_env

    def rate(env: gym.Env) -> float:
        return float(np.mean([run_episode(env, "heuristic", s).fallen for s in seeds]))

    box2d = rate(gym.make("BipedalWalker-v3"))
    env = gym.make("PlanarBiped-v0")
    now = rate(env)
    apply_to_env(env, fitted)
    half = 2 * np.sqrt(max(box2d * (1 - box2d), 0.25 / len(seeds)) / len(seeds))
    return {
        "box2d": box2d,
        "low": box2d - half,
        "high": box2d + half,
        "before": now,
        "fitted": rate(env),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=4, help="seeds (initial pushes) per sequence")
    parser.add_argument("--steps", type=int, default=50, help="control steps compared (50 = 1 s)")
    parser.add_argument("--samples", type=int, default=48, help="random starts screened")
    parser.add_argument("--iters", type=int, default=15, help="optimizer iterations")
    parser.add_argument("--write", action="store_true", help="write the fit into the XML")
    parser.add_argument("--json", default="docs/comparison/fit_model.json", help="results file")
    args = parser.parse_args()

    from mujoco import sysid

    start = time.perf_counter()
    # Held-out runs use other seeds (other pushes, other heuristic replays) as well.
    fit_meas = box2d_trajectories(FIT_SEQUENCES, range(args.seeds), args.steps)
    held_meas = box2d_trajectories(
        HELD_OUT_SEQUENCES, range(args.seeds, 2 * args.seeds), args.steps
    )
    fit = Residual(fit_meas, args.steps)
    base = read_model_values(fit.model)
    held = Residual(held_meas, args.steps)
    before = {"fit": fit.cost(base), "held_out": held.cost(base)}
    print(f"model now: {json.dumps(base)}")
    print(f"cost before: fit {before['fit']:.4f}, held-out {before['held_out']:.4f}")
    # The error is rugged (contacts switch on and off), so a local least-squares fit starts
    # from the best of the current model and a screen of random points of the unit box.
    rng = np.random.default_rng(0)
    starts = [np.array([k.unit(base[k.name]) for k in KNOBS]).clip(0.02, 0.98)]
    starts += list(rng.uniform(0.02, 0.98, (args.samples, len(KNOBS))))
    costs = [fit.cost(fit.values(u)) for u in starts]
    u0 = starts[int(np.argmin(costs))]
    print(f"best of {len(starts)} starts: fit {min(costs):.4f}")

    params = sysid.ParameterDict()
    for k, u in zip(KNOBS, u0, strict=True):
        params.add(sysid.Parameter(k.name, u, 0.0, 1.0))
    opt, _ = sysid.optimize(
        params, fit, optimizer="mujoco", verbose=False, max_iters=args.iters, eps=1e-3
    )
    u = opt.as_vector()
    fitted = fit.values(u)
    after = {"fit": fit.cost(fitted), "held_out": held.cost(fitted)}
    print(f"fitted:    {json.dumps({k: round(v, 5) for k, v in fitted.items()})}")
    print(f"cost after:  fit {after['fit']:.4f}, held-out {after['held_out']:.4f}")
    print(f"{fit.evaluations + held.evaluations} rollouts, {time.perf_counter() - start:.0f} s")
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    result = {
        "before": base,
        "seeds": args.seeds,
        "steps": args.steps,
        "fitted": fitted,
        "cost_before": before,
        "cost_after": after,
    }
    out.write_text(json.dumps(result, indent=1) + "\n")
    falls = heuristic_fall_rates(fitted)
    result["heuristic_fall_rate"] = falls
    out.write_text(json.dumps(result, indent=1) + "\n")
    print(
        f"heuristic fall rate, seeds 0-19: Box2D {falls['box2d']:.2f} "
        f"[{falls['low']:.2f}, {falls['high']:.2f}], MuJoCo now {falls['before']:.2f}, "
        f"fitted {falls['fitted']:.2f}"
    )
    if args.write:
        # Within Box2D's interval, and no further from Box2D's rate than the model was.
        closed_loop_ok = (
            falls["low"] <= falls["fitted"] <= falls["high"]
            and abs(falls["fitted"] - falls["box2d"])
            <= abs(falls["before"] - falls["box2d"]) + 0.05
        )
        if after["held_out"] < before["held_out"] and closed_loop_ok:
            write_xml(model_path(), fitted)
            print(f"wrote the fit into {model_path()}")
        else:
            print("not a clear improvement (see above); the model is left as it is")


if __name__ == "__main__":
    main()
