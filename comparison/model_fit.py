"""Model fitting against Box2D: the knobs, their model fields, and the one-step residual.

Used by ``python -m tools.fit_model`` (which runs ``mujoco.sysid.optimize`` over them and
writes a fit into the model file through ``tools.model_xml``) and by the report, which lists the
knobs' current values. Box2D's source gives shapes, masses, friction and the motor law, but
not what MuJoCo needs in their place: contact and joint-limit stiffness and damping (Box2D's are
rigid, solved by iteration), the contact margin standing in for Box2D's polygon skin, joint
armature and damping, and how hard the motors' velocity constraint is.

The residual is a teacher-forced prediction error: Box2D's walker plays a sequence (its heuristic
walk, or an open-loop one) and every few steps PlanarBiped-v1 is put into Box2D's state and
plays the next few of Box2D's actions. Whole trajectories are no use here: both walkers are
chaotic, so two rollouts part within a few tenths of a second whatever the parameters, and
their gap measures that chaos more than the model.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

from bipedal_mj.model import model_path
from comparison.sequences import named_sequences
from comparison.trajectories import (
    BOX2D_ID,
    MUJOCO_ID,
    STATE_NAMES,
    aligned_start,
    box2d_readings,
    box2d_state,
    mujoco_readings,
)


@functools.cache
def _names_model() -> mujoco.MjModel:
    """Ids only: every model built from planar_biped.xml numbers the walker's parts alike."""
    return mujoco.MjModel.from_xml_path(str(model_path()))


# The state compared (``STATE_NAMES``), with the scale that makes one unit of residual (a
# "typical" one-step error).
STATE_SCALES = {
    "x": 0.01,
    "y": 0.01,
    "angle": 0.01,
    "angular_velocity": 0.1,
    "vx": 0.05,
    "vy": 0.05,
    "hip_1_angle": 0.02,
    "knee_1_angle": 0.02,
    "hip_2_angle": 0.02,
    "knee_2_angle": 0.02,
    "hip_1_speed": 0.5,
    "knee_1_speed": 0.5,
    "hip_2_speed": 0.5,
    "knee_2_speed": 0.5,
}
assert tuple(STATE_SCALES) == STATE_NAMES
_SCALES = np.array(list(STATE_SCALES.values()))
WALKER_GEOMS = ("hull", "upper_leg_1", "lower_leg_1", "upper_leg_2", "lower_leg_2")
JOINTS = ("hip_1", "knee_1", "hip_2", "knee_2")
MOTOR_TENDONS = tuple(f"motor_{j}" for j in JOINTS)


@dataclass(frozen=True)
class Knob:
    """One fitted quantity; the optimizer sees it as u in [0, 1], mapped (log-)linearly."""

    name: str
    low: float
    high: float
    log: bool

    def value(self, u: float) -> float:
        u = min(max(float(u), 0.0), 1.0)
        if self.log:
            return math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low)))
        return self.low + u * (self.high - self.low)

    def unit(self, v: float) -> float:
        v = min(max(v, self.low), self.high)
        if self.log:
            return (math.log(v) - math.log(self.low)) / (math.log(self.high) - math.log(self.low))
        return (v - self.low) / (self.high - self.low)


KNOBS = (
    Knob("contact_timeconst", 0.008, 0.05, True),  # walker geoms' solref[0]
    Knob("contact_dampratio", 0.3, 3.0, False),  # solref[1]
    Knob("margin", 0.005, 0.025, False),  # Box2D's skin: polygon radius 0.01 on each side
    Knob("limit_timeconst", 0.008, 0.05, True),  # joints' solreflimit[0]
    Knob("limit_dampratio", 0.5, 8.0, False),  # solreflimit[1]
    Knob("limit_impedance", 0.9, 0.999, False),  # solimplimit d0 = d_width
    Knob("armature", 1e-4, 0.03, True),
    Knob("damping", 1e-3, 0.5, True),
    Knob("motor_timeconst", 0.008, 0.05, True),  # motor tendons' solreffriction[0]
    Knob("motor_impedance", 0.9, 0.999, False),  # solimpfriction d0 = d_width
)


def read_model_values(model: mujoco.MjModel) -> dict[str, float]:
    """The knobs' values in a compiled model (walker geom / joint / motor 0)."""
    g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, WALKER_GEOMS[1])
    j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, JOINTS[0])
    t = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TENDON, MOTOR_TENDONS[0])
    d = model.jnt_dofadr[j]
    return {
        "contact_timeconst": float(model.geom_solref[g, 0]),
        "contact_dampratio": float(model.geom_solref[g, 1]),
        "margin": float(model.geom_margin[g]),
        "limit_timeconst": float(model.jnt_solref[j, 0]),
        "limit_dampratio": float(model.jnt_solref[j, 1]),
        "limit_impedance": float(model.jnt_solimp[j, 0]),
        "armature": float(model.dof_armature[d]),
        "damping": float(model.dof_damping[d]),
        "motor_timeconst": float(model.tendon_solref_fri[t, 0]),
        "motor_impedance": float(model.tendon_solimp_fri[t, 0]),
    }


def write_model_values(model: mujoco.MjModel, values: dict[str, float]) -> None:
    """Write the knobs into a compiled model in place (the walker's geoms, joints, motors)."""
    _write(lambda name: getattr(model, name), values, model)


def apply_to_env(env: gym.Env, values: dict[str, float]) -> None:
    """Give a made PlanarBiped-v1 the knob ``values``: into its model and into its batch's
    per-walker fields (``batch.expand``), which are what the step reads."""
    physics = env.unwrapped.physics
    write_model_values(physics.model, values)
    _write(lambda name: physics.batch.expand(name)[0], values, physics.model)
    physics.batch.set_const()


def impedance_pair(d0: float) -> tuple[float, float]:
    """solimp (d0, d_width): the impedance rises from d0 halfway to 1 over the solimp width."""
    return d0, min(d0 + 0.5 * (1 - d0), 0.9999)


def _write(field, values: dict[str, float], model: mujoco.MjModel) -> None:
    """Write ``values`` through ``field`` at the walker's ids in ``model`` (the candidate's
    open knees add joints and probes, so its ids are not the model file's)."""
    for name in WALKER_GEOMS:
        g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)
        field("geom_solref")[g] = values["contact_timeconst"], values["contact_dampratio"]
        field("geom_margin")[g] = values["margin"]
    for name in JOINTS:
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        field("jnt_solref")[j] = values["limit_timeconst"], values["limit_dampratio"]
        field("jnt_solimp")[j, :2] = impedance_pair(values["limit_impedance"])
        d = model.jnt_dofadr[j]
        field("dof_armature")[d] = values["armature"]
        field("dof_damping")[d] = values["damping"]
    for name in MOTOR_TENDONS:
        t = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TENDON, name)
        field("tendon_solref_fri")[t, 0] = values["motor_timeconst"]
        field("tendon_solimp_fri")[t, :2] = impedance_pair(values["motor_impedance"])


# -- measurements ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Box2DRun:
    """Box2D's walker playing one sequence from the aligned start of ``seed``.

    ``qpos``, ``qvel`` (steps + 1, 7) are its states in PlanarBiped's coordinates
    (``box2d_state``), ``readings`` (steps + 1, 14) the same states as ``box2d_readings`` rows, and
    ``actions`` (steps, 4) what it played; the run stops early where Box2D's episode ended.
    ``obstacle_contacts`` (steps + 1,) has, per state, which walker parts touch a hardcore
    obstacle (``OBSTACLE_CONTACT`` bits; always 0 on normal courses).
    """

    name: str
    seed: int
    qpos: np.ndarray
    qvel: np.ndarray
    readings: np.ndarray
    actions: np.ndarray
    obstacle_contacts: np.ndarray
    hardcore: bool = False
    leg_contacts: np.ndarray | None = None  # (steps + 1, 2): the observation's ground flags
    fell: bool = False  # the run ended in a fall (the hull touched the ground, or x < 0)


# Bits of Box2DRun.obstacle_contacts: which walker parts touch an obstacle polygon.
OBSTACLE_CONTACT = {"hull": 1, "upper leg": 2, "lower leg": 4}


def box2d_obstacle_contacts(env: gym.Env) -> int:
    """Which of Box2D's walker parts touch an obstacle polygon (stump, stair, pit wall) now."""
    import Box2D

    u = env.unwrapped
    parts = {u.hull: OBSTACLE_CONTACT["hull"]}
    for k, leg in enumerate(u.legs):  # upper 1, lower 1, upper 2, lower 2
        parts[leg] = OBSTACLE_CONTACT["lower leg" if k % 2 else "upper leg"]
    bits = 0
    for contact in u.world.contacts:
        if not contact.touching:
            continue
        a, b = contact.fixtureA, contact.fixtureB
        for mine, other in ((a, b), (b, a)):
            obstacle = isinstance(other.shape, Box2D.b2PolygonShape) and other.body in u.terrain
            if mine.body in parts and obstacle:
                bits |= parts[mine.body]
    return bits


def record_box2d_runs(
    names: tuple[str, ...],
    seeds: Iterable[int],
    steps: int,
    hardcore: bool = False,
    walkers: Mapping[str, Callable[[], Callable[[np.ndarray], np.ndarray]]] | None = None,
) -> list[Box2DRun]:
    """Box2D's runs of every sequence in ``names``: "heuristic" is its closed-loop walker, a
    name in ``walkers`` a controller made fresh per run by ``walkers[name]()``, any other name
    one of ``comparison.sequences``' open-loop sequences."""
    from bipedal_mj.heuristic import HeuristicWalker

    walkers = {"heuristic": HeuristicWalker, **(walkers or {})}
    env = gym.make(BOX2D_ID, hardcore=hardcore, max_episode_steps=max(steps, 1))
    fixed = named_sequences(steps)
    runs = []
    for name in names:
        for seed in seeds:
            obs = aligned_start(env, seed)
            policy = walkers[name]() if name in walkers else None
            states, readings, actions = [box2d_state(env)], [box2d_readings(env)], []
            contacts = [box2d_obstacle_contacts(env) if hardcore else 0]
            legs, fell = [obs[[8, 13]]], False
            for t in range(steps):
                action = policy(obs) if policy is not None else fixed[name][t]
                obs, _, terminated, truncated, _ = env.step(action)
                actions.append(np.asarray(action, dtype=np.float64))
                states.append(box2d_state(env))
                readings.append(box2d_readings(env))
                contacts.append(box2d_obstacle_contacts(env) if hardcore else 0)
                legs.append(obs[[8, 13]])
                if terminated or truncated:
                    fell = bool(env.unwrapped.game_over or env.unwrapped.hull.position[0] < 0)
                    break
            qpos, qvel = (np.array(part) for part in zip(*states, strict=True))
            runs.append(
                Box2DRun(
                    name,
                    seed,
                    qpos,
                    qvel,
                    np.array(readings),
                    np.array(actions),
                    np.array(contacts),
                    hardcore,
                    np.array(legs),
                    fell,
                )  # fmt: skip
            )
    env.close()
    return runs


class TransitionResidual:
    """Teacher-forced error of PlanarBiped-v1 on Box2D runs, per knob setting.

    From every ``stride``-th state of each run, PlanarBiped-v1 starts in Box2D's state and plays
    Box2D's next ``horizon`` actions; the residual is the scaled difference of the two walkers'
    states after each of those steps (``STATE_SCALES``). ``env_kwargs`` go to its
    ``gymnasium.make`` (``frame_skip=5``, say, for another substep count); not ``xml_file``, as
    the knobs are found by their ids in ``planar_biped.xml``.
    """

    def __init__(
        self, runs: list[Box2DRun], horizon: int = 3, stride: int = 4, **env_kwargs: Any
    ) -> None:
        if "xml_file" in env_kwargs:
            raise ValueError(
                "the knobs are read and written by planar_biped.xml's ids: no xml_file"
            )
        hardcore = {run.hardcore for run in runs}
        assert len(hardcore) <= 1, "runs on normal and hardcore courses need a residual each"
        hardcore_courses = hardcore.pop() if hardcore else False
        self.env = gym.make(MUJOCO_ID, hardcore=hardcore_courses, **env_kwargs)
        self.model = self.env.unwrapped.physics.model
        self.runs, self.horizon, self.stride = runs, horizon, stride
        self.evaluations = 0

    def values(self, u: np.ndarray) -> dict[str, float]:
        return {k.name: k.value(ui) for k, ui in zip(KNOBS, u, strict=True)}

    def errors(self, values: dict[str, float]) -> np.ndarray:
        """(windows, horizon, 14) scaled state errors with the knobs at ``values``."""
        apply_to_env(self.env, values)
        env = self.env.unwrapped  # stepped past its episode ends, which these windows ignore
        physics = env.physics
        out = []
        for run in self.runs:
            env.reset(seed=run.seed)  # the same course as Box2D's
            for start in range(0, len(run.actions) - self.horizon + 1, self.stride):
                physics.place_walker(0, run.qpos[start], run.qvel[start])
                physics.batch.forward()
                window = []
                for k in range(start, start + self.horizon):
                    env.step(run.actions[k].astype(np.float32))
                    window.append(mujoco_readings(physics) - run.readings[k + 1])
                out.append(window)
        self.evaluations += 1
        err = np.array(out) / _SCALES
        return np.nan_to_num(err, nan=100.0, posinf=100.0, neginf=-100.0)

    def errors_in_units(self, values: dict[str, float] | None = None) -> np.ndarray:
        """``errors`` in the quantities' own units (m, rad, m/s, rad/s), with the knobs at
        ``values`` or, when None, as the model has them."""
        if values is None:
            values = read_model_values(self.model)
        return self.errors(values) * _SCALES

    def of_values(self, values: dict[str, float]) -> np.ndarray:
        """Normalized residual vector with the knobs at ``values``."""
        r = self.errors(values).ravel()
        return r / math.sqrt(len(r))

    def one(self, u: np.ndarray) -> np.ndarray:
        return self.of_values(self.values(u))

    def __call__(self, x: np.ndarray, params: object = None) -> tuple[list, list, list]:
        """``mujoco.sysid`` residual signature: vectorized over the columns of a 2-D x."""
        if x.ndim == 1:
            return [self.one(x)], [], []
        return [np.stack([self.one(x[:, i]) for i in range(x.shape[1])], axis=1)], [], []

    def cost(self, values: dict[str, float]) -> float:
        r = self.of_values(values)
        return float(r @ r)


# -- landings ----------------------------------------------------------------------------------


def landings(run: Box2DRun) -> np.ndarray:
    """(steps, 2): whether Box2D flags each lower leg, off the ground as the step begins, on it
    at its end."""
    n, legs = len(run.actions), run.leg_contacts
    return (legs[:n] == 0) & (legs[1 : n + 1] == 1)


def knee_errors_at_landings(errors: np.ndarray, runs: list[Box2DRun]) -> tuple[np.ndarray, ...]:
    """The knee-speed entries of one-step ``errors`` (the runs' steps one after another, 14
    columns in ``STATE_SCALES`` order): each leg's at its landings, and at every other step."""
    names = list(STATE_SCALES)
    knees = [names.index("knee_1_speed"), names.index("knee_2_speed")]
    at, elsewhere, start = [], [], 0
    for run in runs:
        lands = landings(run)
        for leg, column in enumerate(knees):
            e = errors[start : start + len(lands), column]
            at.append(e[lands[:, leg]])
            elsewhere.append(e[~lands[:, leg]])
        start += len(lands)
    return np.concatenate(at), np.concatenate(elsewhere)


def landing_summary(errors: np.ndarray, runs: list[Box2DRun]) -> tuple[float, float, float]:
    """(knee-speed RMS error at landings, elsewhere, mean squared scaled error of all 14) from
    one-step ``errors`` (steps, 14) in physical units, the runs' steps one after another
    (``TransitionResidual(runs, horizon=1, stride=1).errors_in_units()[:, 0]``)."""
    landing, other = knee_errors_at_landings(errors, runs)
    rms = lambda a: float(np.sqrt(np.mean(a**2)))  # noqa: E731
    return rms(landing), rms(other), float(np.mean((errors / _SCALES) ** 2))
