"""Do contact parameters or substeps close the landing gap? One-step knee-speed errors at landings.

From every state of Box2D's walks (the heuristic walker on 10 courses and the shipped
``ppo-icm`` on 6, up to 600 steps), PlanarBiped-v0 is put into Box2D's state and plays Box2D's
next action. A landing is a step in which Box2D flags a lower leg that was off the ground at
its start; the table gives the RMS error of that leg's knee speed there and at every other step,
and the mean squared scaled one-step error of all 14 quantities (the fit's residual, horizon 1),
for the model as it is and for each lever changed alone. It also measures, on Box2D, how far
the knee joint's two anchors part at landings and elsewhere: Box2D's time-of-impact sub-step
solves a landing leg's contact without its joints, so the joint opens and the next step's
position correction closes it, which no MuJoCo joint can do.

    python scripts/landing_levers.py
"""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np

import bipedal_mj  # noqa: F401  (registers PlanarBiped-v0)
from comparison.model_fit import (
    STATE_SCALES,
    WALKER_GEOMS,
    TransitionResidual,
    _names_model,
    read_model_values,
    record_box2d_runs,
)
from comparison.policy_gap import walker_runs
from comparison.trajectories import MUJOCO_ID

SOLIMP = (0.9, 0.95, 0.001)  # the walker geoms' contact solimp in planar_biped.xml


def box2d_knee_gaps(seeds: range = range(10), steps: int = 600) -> tuple[np.ndarray, np.ndarray]:
    """Distances between each knee joint's two anchors after Box2D's steps (heuristic walk):
    (at landings of that leg, at every other step)."""
    from bipedal_mj.heuristic import HeuristicWalker

    landing, other = [], []
    for seed in seeds:
        env = gym.make("BipedalWalker-v3")
        obs, _ = env.reset(seed=seed)
        walker, knees = HeuristicWalker(), env.unwrapped.joints[1::2]
        before = obs[[8, 13]]
        for _ in range(steps):
            obs, _, terminated, truncated, _ = env.step(walker(obs))
            now = obs[[8, 13]]
            for leg, joint in enumerate(knees):
                gap = float(np.linalg.norm(np.subtract(joint.anchorA, joint.anchorB)))
                (landing if before[leg] == 0 and now[leg] == 1 else other).append(gap)
            before = now
            if terminated or truncated:
                break
        env.close()
    return np.array(landing), np.array(other)


def main() -> None:
    landing, other = box2d_knee_gaps()
    for label, gaps in (("at landings", landing), ("elsewhere", other)):
        print(
            f"Box2D knee anchors apart {label}: mean {gaps.mean():.4f}, "
            f"90th percentile {np.percentile(gaps, 90):.4f} ({len(gaps)} leg-steps)"
        )
    print()
    runs = record_box2d_runs(("heuristic",), range(10), 600) + walker_runs("ppo-icm", range(6), 600)
    residual = TransitionResidual(runs, horizon=1, stride=1)
    base = read_model_values(residual.model)
    names, scales = list(STATE_SCALES), np.array(list(STATE_SCALES.values()))
    knees = [names.index("knee_1_speed"), names.index("knee_2_speed")]
    geoms = [mujoco.mj_name2id(_names_model(), mujoco.mjtObj.mjOBJ_GEOM, n) for n in WALKER_GEOMS]

    def measure(values: dict[str, float], solimp=SOLIMP) -> tuple[float, float, float]:
        physics = residual.env.unwrapped.physics
        for g in geoms:
            physics.model.geom_solimp[g, :3] = solimp
            physics.batch.expand("geom_solimp")[0][g, :3] = solimp
        physics.batch.set_const()
        errors = residual.errors(values)[:, 0] * scales
        landing, other, start = [], [], 0
        for run in runs:
            n, legs = len(run.actions), run.leg_contacts
            for leg, column in enumerate(knees):
                lands = (legs[:n, leg] == 0) & (legs[1 : n + 1, leg] == 1)
                landing.append(errors[start : start + n, column][lands])
                other.append(errors[start : start + n, column][~lands])
            start += n
        rms = lambda parts: float(np.sqrt(np.mean(np.concatenate(parts) ** 2)))  # noqa: E731
        return rms(landing), rms(other), float(np.mean((errors / scales) ** 2))

    variants = [("the model as it is", base, SOLIMP)]
    for timeconst, dampratio in [(0.008, 1.185), (0.008, 2.0), (0.0141, 2.5), (0.02, 1.185)]:
        values = {**base, "contact_timeconst": timeconst, "contact_dampratio": dampratio}
        variants.append((f"contact solref {timeconst} {dampratio}", values, SOLIMP))
    for solimp in [(0.99, 0.999, 0.001), (0.8, 0.95, 0.001), (0.9, 0.95, 0.01)]:
        variants.append((f"contact solimp {' '.join(map(str, solimp))}", base, solimp))
    for margin in (0.01, 0.025):
        variants.append((f"margin {margin}", {**base, "margin": margin}, SOLIMP))
    print("| lever | knee-speed error at landings | elsewhere | mean squared scaled error |")
    print("|---|---|---|---|")
    for label, values, solimp in variants:
        print(f"| {label} | " + " | ".join(f"{v:.3f}" for v in measure(values, solimp)) + " |")
    for frame_skip in (10, 20):
        residual.env.close()
        residual.env = gym.make(MUJOCO_ID, frame_skip=frame_skip)
        residual.model = residual.env.unwrapped.physics.model
        label = f"{frame_skip} substeps a step"
        print(f"| {label} | " + " | ".join(f"{v:.3f}" for v in measure(base)) + " |")


if __name__ == "__main__":
    main()
