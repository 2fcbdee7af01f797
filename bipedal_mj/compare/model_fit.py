"""Model fitting against Box2D trajectories: the knobs, their model fields, the residual.

Used by ``scripts/fit_model.py`` (which runs ``mujoco.sysid.optimize`` over them) and by the
report, which lists the knobs' current values. Box2D's source gives shapes, masses, friction
and the motor law, but not what MuJoCo needs in their place: contact and joint-limit stiffness
and damping (Box2D's are rigid, solved by iteration), the contact margin standing in for
Box2D's polygon skin, joint armature and damping, and the velocity servo's gain.

The rollouts go through ``PlanarBiped-v0`` itself rather than ``mujoco.sysid``'s default
``mj_rollout``: the Box2D motor law rewrites each actuator's torque limit every control step
and the terrain tiles move with the walker. Candidate values are written into the env's
compiled model in place.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np

from bipedal_mj.compare.sequences import actions_for
from bipedal_mj.compare.trajectories import BOX2D_ID, MUJOCO_ID, Trajectory, record
from bipedal_mj.model import model_path

# Ids only: every model built from planar_biped.xml numbers the walker's parts alike.
_NAMES_MODEL = mujoco.MjModel.from_xml_path(str(model_path()))

# Signals compared, with the scale that makes one unit of residual (a "typical" error).
SCALES = {
    "hull_angle": 0.05,
    "hull_angular_velocity": 0.5,
    "x_velocity": 0.2,
    "y_velocity": 0.2,
    "hull_height": 0.02,
    "hip_1_angle": 0.05,
    "knee_1_angle": 0.05,
    "hip_2_angle": 0.05,
    "knee_2_angle": 0.05,
    "hip_1_speed": 1.0,
    "knee_1_speed": 1.0,
    "hip_2_speed": 1.0,
    "knee_2_speed": 1.0,
}
WALKER_GEOMS = ("hull", "upper_leg_1", "lower_leg_1", "upper_leg_2", "lower_leg_2")
JOINTS = ("hip_1", "knee_1", "hip_2", "knee_2")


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
    Knob("kv", 100.0, 10000.0, True),
)


def read_model_values(model: mujoco.MjModel) -> dict[str, float]:
    """The knobs' values in a compiled model (walker geom / joint / actuator 0)."""
    g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, WALKER_GEOMS[1])
    j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, JOINTS[0])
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
        "kv": float(model.actuator_gainprm[0, 0]),
    }


def write_model_values(model: mujoco.MjModel, values: dict[str, float]) -> None:
    """Write the knobs into a compiled model in place (the walker's geoms, joints, motors)."""
    _write(lambda name: getattr(model, name), values)


def apply_to_env(env: gym.Env, values: dict[str, float]) -> None:
    """Give a made PlanarBiped-v0 the knob ``values``: into its model and, where its physics
    steps a ``mujoco.batch``, into the batch's per-walker fields (``batch.expand``)."""
    physics = env.unwrapped.physics
    write_model_values(physics.model, values)
    batch = getattr(physics, "batch", None)
    if batch is not None:
        _write(lambda name: batch.expand(name)[0], values)
        batch.set_const()


def _write(field, values: dict[str, float]) -> None:
    model = _NAMES_MODEL
    for name in WALKER_GEOMS:
        g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)
        field("geom_solref")[g] = values["contact_timeconst"], values["contact_dampratio"]
        field("geom_margin")[g] = values["margin"]
    for name in JOINTS:
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        field("jnt_solref")[j] = values["limit_timeconst"], values["limit_dampratio"]
        imp = values["limit_impedance"]
        field("jnt_solimp")[j, :2] = imp, min(imp + 0.5 * (1 - imp), 0.9999)
        d = model.jnt_dofadr[j]
        field("dof_armature")[d] = values["armature"]
        field("dof_damping")[d] = values["damping"]
    field("actuator_gainprm")[:, 0] = values["kv"]
    field("actuator_biasprm")[:, 2] = -values["kv"]


def box2d_trajectories(
    names: tuple[str, ...], seeds: range, steps: int
) -> dict[tuple[str, int], Trajectory]:
    """Box2D's trajectories, the measurements."""
    env = gym.make(BOX2D_ID)
    out = {
        (n, s): record(env, s, actions_for(n, s, steps), stop_on_end=False)
        for n in names
        for s in seeds
    }
    env.close()
    return out


class Residual:
    """Tracking error of PlanarBiped-v0 against the Box2D trajectories, per knob setting."""

    def __init__(self, measured: dict[tuple[str, int], Trajectory], steps: int) -> None:
        self.env = gym.make(MUJOCO_ID)
        self.model = self.env.unwrapped.physics.model
        self.measured = measured
        self.steps = steps
        self.actions = {key: actions_for(*key, steps) for key in measured}
        self.evaluations = 0

    def values(self, u: np.ndarray) -> dict[str, float]:
        return {k.name: k.value(ui) for k, ui in zip(KNOBS, u, strict=True)}

    def one(self, u: np.ndarray) -> np.ndarray:
        return self.of_values(self.values(u))

    def of_values(self, values: dict[str, float]) -> np.ndarray:
        """Normalized residual vector with the knobs at ``values``."""
        apply_to_env(self.env, values)
        parts = []
        for (name, seed), want in self.measured.items():
            got = record(self.env, seed, self.actions[(name, seed)], stop_on_end=False)
            for signal, scale in SCALES.items():
                diff = (got[signal][1:] - want[signal][1:]) / scale
                parts.append(np.nan_to_num(diff, nan=10.0, posinf=10.0, neginf=-10.0))
        self.evaluations += 1
        r = np.concatenate(parts)
        return r / math.sqrt(len(r))

    def __call__(self, x: np.ndarray, params: object = None) -> tuple[list, list, list]:
        """``mujoco.sysid`` residual signature: vectorized over the columns of a 2-D x."""
        if x.ndim == 1:
            return [self.one(x)], [], []
        return [np.stack([self.one(x[:, i]) for i in range(x.shape[1])], axis=1)], [], []

    def cost(self, values: dict[str, float]) -> float:
        r = self.of_values(values)
        return float(r @ r)


def _fmt(v: float) -> str:
    return f"{v:.4g}"


def write_xml(path: Path, values: dict[str, float]) -> None:
    """Targeted attribute edits of the walker's defaults in ``planar_biped.xml``."""
    text = path.read_text()

    def sub(pattern: str, repl: str) -> None:
        nonlocal text
        text, n = re.subn(pattern, repl, text, count=1, flags=re.S)
        if n != 1:
            raise RuntimeError(f"pattern not found in {path}: {pattern}")

    geom = r'(<default class="walker">\s*<geom [^>]*?)'
    sub(geom + r'margin="[^"]*"', rf'\g<1>margin="{_fmt(values["margin"])}"')
    sub(
        geom + r'solref="[^"]*"',
        rf'\g<1>solref="{_fmt(values["contact_timeconst"])} {_fmt(values["contact_dampratio"])}"',
    )
    imp = values["limit_impedance"]
    joint = (
        f'<joint armature="{_fmt(values["armature"])}" damping="{_fmt(values["damping"])}" '
        f'solreflimit="{_fmt(values["limit_timeconst"])} {_fmt(values["limit_dampratio"])}" '
        f'solimplimit="{_fmt(imp)} {_fmt(min(imp + 0.5 * (1 - imp), 0.9999))} 0.001"/>'
    )
    sub(r'(<default class="walker">.*?)<joint [^>]*/>', rf"\g<1>{joint}")
    sub(r'(<default class="walker">.*?<velocity )kv="[^"]*"', rf'\g<1>kv="{_fmt(values["kv"])}"')
    path.write_text(text)
