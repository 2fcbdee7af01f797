"""Fit the walker's unreadable parameters to Box2D with ``mujoco.sysid``.

Box2D's source gives the shapes, masses, friction and motor law, but not the numbers MuJoCo
needs in their place: how stiff and damped contacts and joint limits are (Box2D's are rigid,
solved by iteration), the contact margin that stands in for Box2D's polygon skin, joint
armature and damping, and how hard the motors' velocity constraint is. This script finds them
by system identification: Box2D's walker plays its heuristic walk and open-loop sequences
(``comparison.sequences``), PlanarBiped-v1 is put into Box2D's state every few steps and
plays Box2D's next actions, and ``mujoco.sysid.optimize`` (MuJoCo's bounded Levenberg-Marquardt)
minimizes the scaled prediction error (``comparison.model_fit.TransitionResidual``). It
fits on ``FIT_SEQUENCES`` and reports the error on ``HELD_OUT_SEQUENCES`` (other sequences,
other seeds) before and after.

    pip install "mujoco[sysid]"
    python -m tools.fit_model [--seeds 4] [--steps 400] [--iters 15] [--substeps 4] [--write]

``--substeps`` fits (and judges) the model stepped in another count of substeps a control step
(PlanarBiped-v1 takes 4, v0 5).

Every env id steps ``envs/planar_biped.xml`` (the ids differ only in their substeps), so a fit
written into it changes the dynamics of all of them: it needs a new id, and the older ids a way
to keep the parameters they were fitted with, before it is written (the env's version history).

``--write`` puts the fitted values into ``envs/planar_biped.xml`` (``tools.model_xml``) only
if they lower the held-out error *and* leave at least as many of the report's heuristic checks
(mean return, fall rate, distance of Box2D's heuristic walker over seeds 0-19 within Box2D's
spread) passing as before: a model that predicts Box2D's next steps better but changes how the
closed-loop walker fares is not an improvement for this env.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

import bipedal_mj  # noqa: F401  (registers PlanarBiped-v1)
from bipedal_mj.model import model_path
from bipedal_mj.registration import V2_KWARGS
from comparison.model_fit import KNOBS, TransitionResidual, read_model_values, record_box2d_runs
from comparison.sequences import FIT_SEQUENCES, HELD_OUT_SEQUENCES
from comparison.trajectories import MUJOCO_ID
from tools.model_xml import as_written, write_xml


def closed_loop_checks(
    values: dict[str, float] | None, seeds: range = range(20), **env_kwargs: Any
) -> dict:
    """The report's heuristic checks with the knobs at ``values`` (None: the model as it is),
    PlanarBiped-v1 made with ``env_kwargs`` (another ``frame_skip``, the v2 candidate's)."""
    import gymnasium as gym

    from comparison.common import ENV_IDS
    from comparison.controllers import ControllerResults, heuristic_checks, run_episode
    from comparison.model_fit import apply_to_env

    episodes = {}
    for env_id in ENV_IDS:
        env = gym.make(env_id, **env_kwargs) if env_id == ENV_IDS[1] else gym.make(env_id)
        if values is not None and env_id == ENV_IDS[1]:
            apply_to_env(env, values)
        episodes[("heuristic", env_id)] = [run_episode(env, "heuristic", s) for s in seeds]
    checks = heuristic_checks(ControllerResults(list(seeds), episodes))
    return {
        c.what: {"box2d": c.box2d.mean, "mujoco": c.mujoco.mean, "low": c.low, "high": c.high}
        for c in checks
    } | {"passing": int(sum(c.ok for c in checks))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=4, help="seeds (initial pushes) per sequence")
    parser.add_argument("--steps", type=int, default=400, help="longest Box2D run, control steps")
    parser.add_argument("--horizon", type=int, default=3, help="steps predicted from each state")
    parser.add_argument("--stride", type=int, default=4, help="steps between predicted states")
    parser.add_argument("--samples", type=int, default=48, help="random starts screened")
    parser.add_argument("--iters", type=int, default=15, help="optimizer iterations")
    parser.add_argument("--substeps", type=int, default=None, help="substeps a step (id's: 4)")
    parser.add_argument("--landing", action="store_true", help="fit the v2 candidate")
    parser.add_argument("--write", action="store_true", help="write the fit into the XML")
    parser.add_argument("--json", default="comparison/fit_model.json", help="results file")
    args = parser.parse_args()
    if args.write and args.landing:
        parser.error("--write puts a fit into the v1 model file; the candidate's is not kept there")

    from mujoco import sysid

    start = time.perf_counter()
    seeds, held_seeds = range(args.seeds), range(args.seeds, 2 * args.seeds)
    env_kwargs = {} if args.substeps is None else {"frame_skip": args.substeps}
    if args.landing:
        env_kwargs |= V2_KWARGS
    fit = TransitionResidual(
        record_box2d_runs(FIT_SEQUENCES, seeds, args.steps), args.horizon, args.stride, **env_kwargs
    )
    held = TransitionResidual(
        record_box2d_runs(HELD_OUT_SEQUENCES, held_seeds, args.steps),
        args.horizon,
        args.stride,
        **env_kwargs,
    )
    base = read_model_values(fit.model)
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
    # Judged as the model file will hold it: the walk is chaotic enough to tell the rounding.
    fitted = as_written(fit.values(opt.as_vector()))
    after = {"fit": fit.cost(fitted), "held_out": held.cost(fitted)}
    print(f"fitted:    {json.dumps({k: round(v, 5) for k, v in fitted.items()})}")
    print(f"cost after:  fit {after['fit']:.4f}, held-out {after['held_out']:.4f}")
    print(f"{fit.evaluations + held.evaluations} evaluations, {time.perf_counter() - start:.0f} s")
    result = {
        "env_id": MUJOCO_ID,
        "env_kwargs": env_kwargs,
        "frame_skip": fit.env.unwrapped.physics.frame_skip,
        "before": base,
        "seeds": args.seeds,
        "steps": args.steps,
        "horizon": args.horizon,
        "stride": args.stride,
        "fitted": fitted,
        "cost_before": before,
        "cost_after": after,
        "heuristic": {
            "before": closed_loop_checks(None, **env_kwargs),
            "fitted": closed_loop_checks(fitted, **env_kwargs),
        },
    }
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=1) + "\n")
    checks = result["heuristic"]
    print(
        f"heuristic checks passing (return, fall, distance within Box2D's spread): "
        f"model now {checks['before']['passing']}/3, fitted {checks['fitted']['passing']}/3"
    )
    if args.write:
        closed_loop_ok = checks["fitted"]["passing"] >= checks["before"]["passing"]
        if after["held_out"] < before["held_out"] and closed_loop_ok:
            write_xml(model_path(), fitted)
            print(f"wrote the fit into {model_path()}")
        else:
            print("not a clear improvement (see above); the model is left as it is")


if __name__ == "__main__":
    main()
