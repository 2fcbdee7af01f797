"""Do contact parameters or substeps close the landing gap? One-step knee-speed errors at landings.

From every state of Box2D's walks (the heuristic walker on 10 courses and the shipped
``ppo-icm`` on 6, up to 600 steps), PlanarBiped-v1 is put into Box2D's state and plays Box2D's
next action. A landing is a step in which Box2D flags a lower leg that was off the ground at
its start; the table gives the RMS error of that leg's knee speed there and at every other step,
and the mean squared scaled one-step error of all 14 quantities (the fit's residual, horizon 1),
for the model as it is and for each lever changed alone. It also measures, on Box2D, how far
the knee joint's two anchors part at landings and elsewhere: Box2D's time-of-impact sub-step
solves a landing leg's contact without its joints, so the joint opens and the next step's
position correction closes it, which no MuJoCo hinge can do. The last rows try knees that can
open (two slide dofs under each knee hinge, held by a soft equality constraint), stepped from
the same states on the tiles PlanarBiped-v1 placed, beside the rigid model stepped the same way.
``--substeps`` steps the model in another count of substeps a control step (5: PlanarBiped-v0).

    python -m comparison.studies.landing_levers [--seeds 10] [--steps 600] [--substeps 4]

The numbers in docs/fidelity.md were measured on PlanarBiped-v0, at five substeps:
``python -m comparison.studies.landing_levers --substeps 5`` (its output:
docs/logs/landing_levers-v0.txt).
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path
from unittest import mock

import gymnasium as gym
import mujoco
import numpy as np

import bipedal_mj  # noqa: F401  (registers PlanarBiped-v1)
from bipedal_mj.model import WALKER_JOINTS, build_model, model_path
from bipedal_mj.options import FRAME_SKIP
from bipedal_mj.physics import drive_motors, substep_timestep
from bipedal_mj.tiles import N_GROUND_TILES
from comparison.model_fit import (
    WALKER_GEOMS,
    TransitionResidual,
    _names_model,
    landing_summary,
    read_model_values,
    record_box2d_runs,
)
from comparison.studies.policy_gap import walker_runs
from comparison.trajectories import MUJOCO_ID, mujoco_readings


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


def compliant_knee_model(
    solref: tuple[float, float], frame_skip: int = FRAME_SKIP
) -> mujoco.MjModel:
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
    # The slides put qpos out of the layout build_model checks for (the walker's seven joints
    # first), which the env's physics reads by position; this script reads joints by name, so
    # the check is told the compliant layout instead.
    layout = ("root_x", "root_z", "root_pitch", "hip_1", "knee_1_x", "knee_1_z", "knee_1")
    layout += ("hip_2", "knee_2_x", "knee_2_z", "knee_2")
    with tempfile.TemporaryDirectory() as tmp, mock.patch("bipedal_mj.model.WALKER_JOINTS", layout):
        path = Path(tmp) / "compliant_knees.xml"
        path.write_text(xml)
        model, _ = build_model(N_GROUND_TILES, 0, path=path)
    model.opt.timestep = substep_timestep(frame_skip)
    return model


def stepped_errors(
    runs: list, model: mujoco.MjModel, stop_at_impact: bool = False, frame_skip: int = FRAME_SKIP
) -> np.ndarray:
    """One-step errors (steps, 14) of ``model`` from Box2D's states, in ``frame_skip``
    substeps: the walker's joints set by name (any other dof at rest), the motors driven as
    PlanarBiped-v1's, on the tiles that PlanarBiped-v1 (at ``frame_skip``) placed for the same
    step. ``stop_at_impact`` (knees that open only) copies Box2D's time-of-impact sub-step: at
    the substep where a lower leg that began the step off the ground first touches it, that leg
    alone is stopped (its knee's slides and hinge take the velocities that zero its own), and
    the joint's equality then pulls it back."""
    env = gym.make(MUJOCO_ID, frame_skip=frame_skip).unwrapped
    physics, data = env.physics, mujoco.MjData(model)

    def joint(name: str) -> int:
        return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)

    qadr = [model.jnt_qposadr[joint(j)] for j in WALKER_JOINTS]
    vadr = [model.jnt_dofadr[joint(j)] for j in WALKER_JOINTS]
    rotors = [model.jnt_dofadr[joint(f"rotor_{j}")] for j in WALKER_JOINTS[3:]]
    tendon = mujoco.mjtObj.mjOBJ_TENDON
    motors = [mujoco.mj_name2id(model, tendon, f"motor_{j}") for j in WALKER_JOINTS[3:]]
    # The env's motor law (bipedal_mj.physics) writes one walker's rotor speeds and torque limits.
    speeds, torque_limits = np.zeros((1, len(motors))), np.zeros((1, len(motors)))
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
            drive_motors(np.clip(action, -1.0, 1.0)[None], speeds, torque_limits)
            data.qvel[rotors], model.tendon_frictionloss[motors] = speeds[0], torque_limits[0]
            if stop_at_impact:
                _step_stopping_landing_legs(model, data, frame_skip)
            else:
                mujoco.mj_step(model, data, frame_skip)
            # The readings of the stepped state, as BipedPhysics.readings computes them.
            physics.qpos[0], physics.qvel[0] = data.qpos[qadr], data.qvel[vadr]
            errors.append(mujoco_readings(physics) - run.readings[t + 1])
    env.close()
    # As TransitionResidual's: a blown-up prediction counts as a large error, not as NaN.
    return np.nan_to_num(np.array(errors), nan=100.0, posinf=100.0, neginf=-100.0)


def _step_stopping_landing_legs(
    model: mujoco.MjModel, data: mujoco.MjData, frame_skip: int = FRAME_SKIP
) -> None:
    """The env's substeps (``frame_skip``); before each, a lower leg that touches the ground for
    the first time in this control step is brought to rest through its own knee dofs (slides x,
    z and hinge)."""
    obj = mujoco.mjtObj
    legs = [mujoco.mj_name2id(model, obj.mjOBJ_GEOM, f"lower_leg_{k}") for k in (1, 2)]
    dofs = [
        [model.jnt_dofadr[mujoco.mj_name2id(model, obj.mjOBJ_JOINT, f"knee_{k}{s}")]
         for s in ("_x", "_z", "")]
        for k in (1, 2)
    ]  # fmt: skip
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))

    def touching() -> list[bool]:
        mujoco.mj_forward(model, data)
        geoms = {int(g) for c in data.contact[: data.ncon] for g in (c.geom1, c.geom2)}
        return [leg in geoms for leg in legs]

    stopped = touching()  # a leg already down does not land in this step
    for _ in range(frame_skip):
        for k, now in enumerate(touching()):
            if now and not stopped[k]:
                stopped[k] = True
                body = model.geom_bodyid[legs[k]]
                mujoco.mj_jacBody(model, data, jacp, jacr, body)
                rows = np.stack([jacp[0], jacp[2], jacr[1]])  # planar: x, z and pitch
                dq = np.linalg.solve(rows[:, dofs[k]], -rows @ data.qvel)
                data.qvel[dofs[k]] += dq
        mujoco.mj_step(model, data)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--seeds", type=int, default=10, help="heuristic walker's courses (10)")
    parser.add_argument("--steps", type=int, default=600, help="longest Box2D run (600)")
    parser.add_argument(
        "--substeps", type=int, default=FRAME_SKIP, help="substeps a control step (4; v0: 5)"
    )
    args = parser.parse_args()
    if args.seeds < 1 or args.steps < 1 or args.substeps < 1:
        parser.error("--seeds, --steps and --substeps must be >= 1")
    frame_skip = args.substeps
    print(f"{MUJOCO_ID}'s model at {frame_skip} substeps a control step (v1: 4, v0: 5)")
    landing, other = box2d_knee_gaps(range(args.seeds), args.steps)
    for label, gaps in (("at landings", landing), ("elsewhere", other)):
        print(
            f"Box2D knee anchors apart {label}: mean {gaps.mean():.4f}, "
            f"90th percentile {np.percentile(gaps, 90):.4f} ({len(gaps)} leg-steps)"
        )
    print()
    runs = record_box2d_runs(("heuristic",), range(args.seeds), args.steps)
    runs += walker_runs("ppo-icm", range(max(1, args.seeds * 3 // 5)), args.steps)
    residual = TransitionResidual(runs, horizon=1, stride=1, frame_skip=frame_skip)
    base = read_model_values(residual.model)
    physics = residual.env.unwrapped.physics
    walker = [mujoco.mj_name2id(_names_model(), mujoco.mjtObj.mjOBJ_GEOM, n) for n in WALKER_GEOMS]
    tiles = list(range(physics.model.ngeom))[physics.index.ground_tiles.geoms]
    solref, solimp = physics.model.geom_solref.copy(), physics.model.geom_solimp.copy()

    def set_contacts(geoms: list[int], field: str, value) -> None:
        for model_field in (getattr(physics.model, field), physics.batch.expand(field)[0]):
            model_field[geoms, : len(value)] = value

    def measure(values: dict[str, float], contact_solimp=None) -> tuple[float, float, float]:
        """The one-step table's cells with the knobs at ``values``; MuJoCo mixes a contact's
        solref and solimp from its two geoms' (solmix 1 each: the mean), so a lever sets the
        ground tiles' to the walker's value, making it the contacts' own."""
        set_contacts(tiles, "geom_solref", solref[tiles[0]])
        set_contacts(walker + tiles, "geom_solimp", solimp[walker[0]])
        lever = (values["contact_timeconst"], values["contact_dampratio"])
        if lever != (base["contact_timeconst"], base["contact_dampratio"]):
            set_contacts(tiles, "geom_solref", lever)
        if contact_solimp is not None:
            set_contacts(walker + tiles, "geom_solimp", contact_solimp)
        return landing_summary(residual.errors_in_units(values)[:, 0], runs)

    def row(label: str, cells: tuple[float, float, float]) -> None:
        print(f"| {label} | " + " | ".join(f"{v:.3f}" for v in cells) + " |")

    mixed = (solref[walker[0]] + solref[tiles[0]]) / 2
    print("| lever | knee-speed error at landings | elsewhere | mean squared scaled error |")
    print("|---|---|---|---|")
    row(f"the model as it is (contacts' solref {mixed[0]:.5f} {mixed[1]:.4f})", measure(base))
    for timeconst, dampratio in [(0.008, 1.0), (0.008, 2.0), (0.017, 2.5), (0.03, 1.0)]:
        values = {**base, "contact_timeconst": timeconst, "contact_dampratio": dampratio}
        row(f"contacts' solref {timeconst} {dampratio}", measure(values))
    for contact_solimp in [(0.99, 0.999, 0.001), (0.8, 0.95, 0.001), (0.9, 0.95, 0.01)]:
        label = f"contacts' solimp {' '.join(map(str, contact_solimp))}"
        row(label, measure(base, contact_solimp))
    for margin in (0.01, 0.025):
        row(f"margin {margin}", measure({**base, "margin": margin}))
    rigid, _ = build_model(N_GROUND_TILES, 0)
    rigid.opt.timestep = substep_timestep(frame_skip)
    errors = stepped_errors(runs, rigid, frame_skip=frame_skip)
    row("rigid knees, stepped as the opening ones", landing_summary(errors, runs))
    for solref in [(0.005, 1.0), (0.02, 1.0), (0.04, 1.0)]:
        errors = stepped_errors(
            runs, compliant_knee_model(solref, frame_skip), frame_skip=frame_skip
        )
        row(
            f"knees that open, equality solref {solref[0]} {solref[1]}",
            landing_summary(errors, runs),
        )
    for solref in [(0.02, 1.0), (0.04, 1.0)]:
        model = compliant_knee_model(solref, frame_skip)
        errors = stepped_errors(runs, model, stop_at_impact=True, frame_skip=frame_skip)
        label = f"knees that open, a landing leg stopped at impact, solref {solref[0]} {solref[1]}"
        row(label, landing_summary(errors, runs))
    residual.env.close()
    for frame_skip in (10, 20):
        substeps = TransitionResidual(runs, horizon=1, stride=1, frame_skip=frame_skip)
        row(
            f"{frame_skip} substeps a step", landing_summary(substeps.errors_in_units()[:, 0], runs)
        )
        substeps.env.close()


if __name__ == "__main__":
    main()
