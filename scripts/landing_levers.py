"""Do contact parameters or substeps close the landing gap? One-step knee-speed errors at landings.

From every state of Box2D's walks (the heuristic walker on 10 courses and the shipped
``ppo-icm`` on 6, up to 600 steps), PlanarBiped-v0 is put into Box2D's state and plays Box2D's
next action. A landing is a step in which Box2D flags a lower leg that was off the ground at
its start; the table gives the RMS error of that leg's knee speed there and at every other step,
and the mean squared scaled one-step error of all 14 quantities (the fit's residual, horizon 1),
for the model as it is and for each lever changed alone. It also measures, on Box2D, how far
the knee joint's two anchors part at landings and elsewhere: Box2D's time-of-impact sub-step
solves a landing leg's contact without its joints, so the joint opens and the next step's
position correction closes it, which no MuJoCo hinge can do. The last rows try knees that can
open (two slide dofs under each knee hinge, held by a soft equality constraint), stepped from
the same states on the tiles PlanarBiped-v0 placed, beside the rigid model stepped the same way.

    python scripts/landing_levers.py
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np

import bipedal_mj  # noqa: F401  (registers PlanarBiped-v0)
from bipedal_mj.constants import FPS, MOTORS_TORQUE
from bipedal_mj.model import build_model, model_path
from bipedal_mj.physics import MOTOR_SPEEDS, N_GROUND_TILES
from comparison.model_fit import (
    STATE_SCALES,
    WALKER_GEOMS,
    TransitionResidual,
    _names_model,
    read_model_values,
    record_box2d_runs,
)
from comparison.policy_gap import walker_runs
from comparison.trajectories import MUJOCO_ID, mujoco_readings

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


def summarize(errors: np.ndarray, runs: list) -> tuple[float, float, float]:
    """(knee-speed RMS error at landings, elsewhere, mean squared scaled error of all 14) from
    one-step ``errors`` (steps, 14) in physical units, the runs' steps one after another."""
    names, scales = list(STATE_SCALES), np.array(list(STATE_SCALES.values()))
    knees = [names.index("knee_1_speed"), names.index("knee_2_speed")]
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


def compliant_knee_model(solref: tuple[float, float]) -> mujoco.MjModel:
    """The walker with knees that can open: two slide dofs (x, z) under each knee hinge, held
    at 0 by a soft joint equality with ``solref``, as Box2D's solver holds its joints."""
    xml = model_path().read_text()
    equalities = []
    for knee in ("knee_1", "knee_2"):
        hinge = f'<joint name="{knee}" class="knee"/>'
        assert hinge in xml
        slides = "".join(
            f'<joint name="{knee}_{a}" type="slide" axis="{axis}" armature="0" damping="0"/>'
            for a, axis in (("x", "1 0 0"), ("z", "0 0 1"))
        )
        xml = xml.replace(hinge, slides + hinge)
        equalities += [
            f'<joint joint1="{knee}_{a}" polycoef="0 0 0 0 0" solref="{solref[0]} {solref[1]}" '
            'solimp="0.99 0.999 0.001"/>'
            for a in "xz"
        ]
    xml = xml.replace("</tendon>", "</tendon><equality>" + "".join(equalities) + "</equality>")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "compliant_knees.xml"
        path.write_text(xml)
        model, _ = build_model(N_GROUND_TILES, 0, path=path)
    model.opt.timestep = 1.0 / (FPS * 5)
    return model


_WALKER_JOINTS = ("root_x", "root_z", "root_pitch", "hip_1", "knee_1", "hip_2", "knee_2")


def stepped_errors(runs: list, model: mujoco.MjModel) -> np.ndarray:
    """One-step errors (steps, 14) of ``model`` from Box2D's states: the walker's joints set by
    name (any other dof at rest), the motors driven as PlanarBiped-v0's, on the tiles that
    PlanarBiped-v0 placed for the same step."""
    env = gym.make(MUJOCO_ID).unwrapped
    physics, data = env.physics, mujoco.MjData(model)

    def joint(name: str) -> int:
        return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)

    qadr = [model.jnt_qposadr[joint(j)] for j in _WALKER_JOINTS]
    vadr = [model.jnt_dofadr[joint(j)] for j in _WALKER_JOINTS]
    rotors = [model.jnt_dofadr[joint(f"rotor_{j}")] for j in _WALKER_JOINTS[3:]]
    tendon = mujoco.mjtObj.mjOBJ_TENDON
    motors = [mujoco.mj_name2id(model, tendon, f"motor_{j}") for j in _WALKER_JOINTS[3:]]
    errors = []
    for run in runs:
        env.reset(seed=run.seed)  # the same course as Box2D's
        for t, action in enumerate(run.actions):
            physics.qpos[0], physics.qvel[0] = run.qpos[t], run.qvel[t]
            physics.batch.forward()
            env.step(action.astype(np.float32))  # places the tiles where this step needs them
            batch = physics.batch
            mujoco.mj_resetData(model, data)
            data.mocap_pos[:] = batch.bind("mocap_pos")[0]
            data.mocap_quat[:] = batch.bind("mocap_quat")[0]
            for field in ("geom_size", "geom_aabb", "geom_rbound"):
                getattr(model, field)[:] = batch.expand(field)[0]
            data.qpos[qadr], data.qvel[vadr] = run.qpos[t], run.qvel[t]
            a = np.clip(action, -1.0, 1.0)
            data.qvel[rotors] = MOTOR_SPEEDS * np.sign(a)
            model.tendon_frictionloss[motors] = MOTORS_TORQUE * np.abs(a)
            mujoco.mj_step(model, data, 5)
            # The readings of the stepped state, as BipedPhysics.readings computes them.
            physics.qpos[0], physics.qvel[0] = data.qpos[qadr], data.qvel[vadr]
            errors.append(mujoco_readings(physics) - run.readings[t + 1])
    env.close()
    return np.array(errors)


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
    scales = np.array(list(STATE_SCALES.values()))
    geoms = [mujoco.mj_name2id(_names_model(), mujoco.mjtObj.mjOBJ_GEOM, n) for n in WALKER_GEOMS]

    def measure(values: dict[str, float], solimp=SOLIMP) -> tuple[float, float, float]:
        physics = residual.env.unwrapped.physics
        for g in geoms:
            physics.model.geom_solimp[g, :3] = solimp
            physics.batch.expand("geom_solimp")[0][g, :3] = solimp
        physics.batch.set_const()
        return summarize(residual.errors(values)[:, 0] * scales, runs)

    def row(label: str, cells: tuple[float, float, float]) -> None:
        print(f"| {label} | " + " | ".join(f"{v:.3f}" for v in cells) + " |")

    print("| lever | knee-speed error at landings | elsewhere | mean squared scaled error |")
    print("|---|---|---|---|")
    row("the model as it is", measure(base))
    for timeconst, dampratio in [(0.008, 1.185), (0.008, 2.0), (0.0141, 2.5), (0.02, 1.185)]:
        values = {**base, "contact_timeconst": timeconst, "contact_dampratio": dampratio}
        row(f"contact solref {timeconst} {dampratio}", measure(values))
    for solimp in [(0.99, 0.999, 0.001), (0.8, 0.95, 0.001), (0.9, 0.95, 0.01)]:
        row(f"contact solimp {' '.join(map(str, solimp))}", measure(base, solimp))
    for margin in (0.01, 0.025):
        row(f"margin {margin}", measure({**base, "margin": margin}))
    rigid, _ = build_model(N_GROUND_TILES, 0)
    rigid.opt.timestep = 1.0 / (FPS * 5)
    row("rigid knees, stepped as the opening ones", summarize(stepped_errors(runs, rigid), runs))
    for solref in [(0.005, 1.0), (0.02, 1.0), (0.04, 1.0)]:
        errors = stepped_errors(runs, compliant_knee_model(solref))
        row(f"knees that open, equality solref {solref[0]} {solref[1]}", summarize(errors, runs))
    for frame_skip in (10, 20):
        residual.env.close()
        residual.env = gym.make(MUJOCO_ID, frame_skip=frame_skip)
        residual.model = residual.env.unwrapped.physics.model
        row(f"{frame_skip} substeps a step", measure(base))


if __name__ == "__main__":
    main()
