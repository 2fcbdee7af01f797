"""Domain randomization: each episode of each copy on its own walker, ground and start.

Every knob is a keyword of ``gymnasium.make`` / ``gymnasium.make_vec``, ``<knob>_range`` =
``(low, high)`` (``body_mass_scale_range`` also one pair per body, so that a test can make the hull
alone heavier), off (None) by default. An episode with any knob on draws one value per knob on,
uniformly in its range (``body_mass_scale``: one per body), from a generator seeded by its own
generator's state (``domain_rng``), so its course and push are the plain env's for the same
seed (a ``push_range`` replaces the push, a ``terrain_roughness_range`` scales the course's
slopes). The draws are written into that copy's model
fields at its reset: the batch's per-simulation fields, so nothing is rebuilt and no Python runs
per step. Its reset ``info`` carries them under the knob's name.

| knob | value | scales / sets |
|------|-------|---------------|
| ``body_mass_scale`` | (5,), by ``BODIES`` | each body's mass and inertia |
| ``friction_scale`` | scalar | friction of every contact with the ground (legs 0.707, hull 0.5) |
| ``motor_torque_scale`` | scalar | the motors' torque limit (Box2D's 80) |
| ``motor_speed_scale`` | scalar | the motors' target speeds (hips 4, knees 6 rad/s) |
| ``joint_damping_scale`` | scalar | the hips' and knees' damping |
| ``contact_softness`` | scalar | the contacts' time constant (solref): > 1 softer, < 1 stiffer |
| ``push`` | scalar | the hull's initial push, instead of Box2D's uniform [-5, 5] draw |
| ``terrain_roughness`` | scalar | the grass's bumpiness (1: Box2D's, 0: flat) |

A drawn mass comes with the constants MuJoCo derives from the masses when it compiles (the
subtree masses, and the inverse weights that scale the constraints' regularisation), recomputed
by ``mj_setConst``. Beyond Box2D's +-5 the push's start state is extrapolated along the
tabulated one's linear trend (``bipedal_mj.start_state``): a state Box2D was never seen in.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from mujoco.batch import Batch

from bipedal_mj.constants import INITIAL_RANDOM

BODIES = ("hull", "upper_leg_1", "lower_leg_1", "upper_leg_2", "lower_leg_2")
_LOWER_LEGS = [BODIES.index("lower_leg_1"), BODIES.index("lower_leg_2")]  # landing.LEGS' order
JOINTS = ("hip_1", "knee_1", "hip_2", "knee_2")
MAX_PUSH = 10 * INITIAL_RANDOM  # ten times Box2D's; the start state is extrapolated beyond 5


@dataclass(frozen=True)
class Knob:
    """One randomized quantity: its name (the keyword is ``f"{name}_range"``, the info key
    ``name``), how many values an episode draws, and the interval a range must lie in."""

    name: str
    size: int  # 1: a scalar; else one value per ``BODIES`` entry
    low: float
    high: float
    low_open: bool  # whether ``low`` itself is excluded (a scale of 0 would remove the part)


KNOBS = (
    Knob("body_mass_scale", len(BODIES), 0.0, math.inf, low_open=True),
    Knob("friction_scale", 1, 0.0, math.inf, low_open=True),
    Knob("motor_torque_scale", 1, 0.0, math.inf, low_open=True),
    Knob("motor_speed_scale", 1, 0.0, math.inf, low_open=True),
    Knob("joint_damping_scale", 1, 0.0, math.inf, low_open=False),
    Knob("contact_softness", 1, 0.0, math.inf, low_open=True),
    Knob("push", 1, -MAX_PUSH, MAX_PUSH, low_open=False),
    Knob("terrain_roughness", 1, 0.0, math.inf, low_open=False),
)
RANGE_KEYWORDS = tuple(f"{knob.name}_range" for knob in KNOBS)
_SIZES = {knob.name: knob.size for knob in KNOBS}
# Every knob on: the ranges of the randomization study (the ``solve-randomized`` preset of
# ``agents``, docs/randomization.md), set before any run (no other set was tried); the tests and
# the speed benchmark randomize with them too.
STUDY_RANGES = {
    "body_mass_scale_range": (0.8, 1.2),
    "friction_scale_range": (0.7, 1.3),
    "motor_torque_scale_range": (0.8, 1.1),
    "motor_speed_scale_range": (0.9, 1.1),
    "joint_damping_scale_range": (0.5, 2.0),
    "contact_softness_range": (0.8, 1.5),
    "push_range": (-20.0, 20.0),
    "terrain_roughness_range": (0.0, 2.0),
}


def check_range(knob: Knob, value: Any) -> tuple | None:
    """``value`` as ``(low, high)`` floats (for ``body_mass_scale`` also one such pair per body),
    or None; a ValueError naming the keyword otherwise."""
    if value is None:
        return None
    keyword = f"{knob.name}_range"
    pairs = knob.size > 1 and _is_sequence(value) and all(_is_sequence(v) for v in value)
    if pairs:
        if len(value) != knob.size:
            raise ValueError(
                f"{keyword} must be (low, high) or {knob.size} such pairs (one per body of "
                f"{', '.join(BODIES)}), got {len(value)} pairs"
            )
        return tuple(_check_pair(knob, keyword, v) for v in value)
    return _check_pair(knob, keyword, value)


def _is_sequence(value: Any) -> bool:
    return isinstance(value, list | tuple | np.ndarray)


def _check_pair(knob: Knob, keyword: str, value: Any) -> tuple[float, float]:
    bracket = "(" if knob.low_open else "["
    allowed = f"{bracket}{knob.low:g}, {knob.high:g}]"
    try:
        low, high = (float(v) for v in value)
        ok = not any(isinstance(v, bool) for v in value)
    except (TypeError, ValueError):
        ok = False
    if not ok or not (math.isfinite(low) and math.isfinite(high)):
        raise ValueError(f"{keyword} must be None or (low, high), finite numbers, got {value!r}")
    if low > high:
        raise ValueError(f"{keyword} must have low <= high, got {value!r}")
    below = low <= knob.low if knob.low_open else low < knob.low
    if below or high > knob.high:
        raise ValueError(f"{keyword} must lie within {allowed}, got {value!r}")
    return low, high


def domain_rng(rng: np.random.Generator) -> np.random.Generator:
    """The generator an episode draws its domain values from: seeded by ``rng``'s state (a
    PCG64's, as Gymnasium's ``np_random``), which it leaves as it is, so the episode's course
    and push are what the plain env draws for the same seed, and the same state (a seed, a
    restored snapshot) gives the same values."""
    state = rng.bit_generator.state
    if state.get("bit_generator") != "PCG64":
        raise ValueError(f"domain randomization needs a PCG64 generator, got {state!r:.80}")
    return np.random.default_rng([state["state"]["state"], state["state"]["inc"]])


@dataclass(frozen=True)
class DomainRanges:
    """The ranges of the knobs that are on (checked ``(low, high)``), by knob name."""

    ranges: tuple[tuple[str, tuple], ...]

    @classmethod
    def from_keywords(cls, keywords: dict[str, Any]) -> DomainRanges | None:
        """The ranges among ``keywords`` (``<knob>_range`` -> a ``check_range``-checked value),
        None if every knob is off."""
        on = [(k.name, keywords[f"{k.name}_range"]) for k in KNOBS]
        on = [(name, bounds) for name, bounds in on if bounds is not None]
        return cls(tuple(on)) if on else None

    def __contains__(self, name: str) -> bool:
        return any(name == knob for knob, _ in self.ranges)

    def draw(self, rng: np.random.Generator) -> dict[str, np.ndarray]:
        """One episode's values, in ``KNOBS`` order (so a seed always draws the same)."""
        values = {}
        for name, bounds in self.ranges:
            size = _SIZES[name]
            low, high = np.broadcast_to(np.reshape(bounds, (-1, 2)), (size, 2)).T
            drawn = rng.uniform(low, high)
            values[name] = drawn if size > 1 else drawn[0]
        return values

    def low(self, name: str) -> float:
        """The smallest value the knob ``name`` can draw."""
        return float(np.min(dict(self.ranges)[name]))


# Model fields that MuJoCo computes from the masses when it compiles (mj_setConst), rewritten
# with each drawn mass so the constraints' regularisation follows the walker actually simulated.
MASS_DERIVED_FIELDS = (
    "body_subtreemass", "body_invweight0", "dof_M0", "dof_invweight0", "tendon_invweight0",
)  # fmt: skip
KNOB_FIELDS = {
    "body_mass_scale": ("body_mass", "body_inertia", *MASS_DERIVED_FIELDS),
    "friction_scale": ("geom_friction",),
    "joint_damping_scale": ("dof_damping",),
    "contact_softness": ("geom_solref",),
}


class DomainWriter:
    """Writes an episode's drawn values into one simulation's per-simulation model fields.

    Made once per batch with the knobs that are on; ``fields`` are the model fields it expands
    (a snapshot carries them). The motors' scales go into the physics' own (n, 4) arrays of
    target speeds and torque limits, which ``drive_motors`` reads; with Box2D's landing on, the
    lower legs' masses and the friction go into the landing callback's per-simulation rows too.

    Args:
        ranges: the knobs on.
        model: the compiled walker (its values are the nominal ones every scale multiplies).
        batch: the simulations (``mujoco.batch.Batch``) whose fields it writes.
        motor_speeds, motor_torques: the physics' (n, 4) target speeds and torque limits.
        landing_rows: the landing callback's (n, N_USERDATA) rows, or None without it.
    """

    def __init__(
        self,
        ranges: DomainRanges,
        model: mujoco.MjModel,
        batch: Batch,
        motor_speeds: np.ndarray,
        motor_torques: np.ndarray,
        landing_rows: np.ndarray | None = None,
    ) -> None:
        def ids(obj: mujoco.mjtObj, names: tuple[str, ...]) -> np.ndarray:
            return np.array([mujoco.mj_name2id(model, obj, name) for name in names])

        self.ranges = ranges
        self.fields = tuple(f for knob, fs in KNOB_FIELDS.items() if knob in ranges for f in fs)
        self._nominal = {f: getattr(model, f).copy() for f in self.fields}
        self._views = {f: batch.expand(f) for f in self.fields}
        self._motor_speeds, self._motor_torques = motor_speeds, motor_torques
        self._nominal_motors = motor_speeds[0].copy(), motor_torques[0].copy()
        self.landing_rows = landing_rows
        self._nominal_landing = None if landing_rows is None else landing_rows[0].copy()
        self._bodies = ids(mujoco.mjtObj.mjOBJ_BODY, BODIES)
        self._joint_dofs = model.jnt_dofadr[ids(mujoco.mjtObj.mjOBJ_JOINT, JOINTS)]
        # A scratch copy of the model recomputes the mass-derived constants of each drawn walker.
        self._scratch = copy.copy(model) if "body_mass_scale" in ranges else None
        self._scratch_data = None if self._scratch is None else mujoco.MjData(self._scratch)
        if "contact_softness" in ranges:
            self._check_softness(model)

    def _check_softness(self, model: mujoco.MjModel) -> None:
        # MuJoCo clamps a time constant under two timesteps (its "refsafe"): a range reaching
        # there would not make the contacts as stiff as drawn.
        low = self.ranges.low("contact_softness")
        colliding = (model.geom_contype > 0) | (model.geom_conaffinity > 0)
        stiffest = float(model.geom_solref[colliding, 0].min())
        floor = 2 * model.opt.timestep
        if low * stiffest < floor:
            raise ValueError(
                f"contact_softness_range must start at {floor / stiffest:.3g} or above: a time "
                f"constant of {low:g} x {stiffest:g} s is below two timesteps ({floor:g} s), "
                "where MuJoCo stops stiffening contacts"
            )

    def write(self, i: int, values: dict[str, Any]) -> None:
        """Simulation ``i`` on ``values`` (an episode's draws); knobs it lacks stay nominal."""
        views, nominal = self._views, self._nominal
        mass_scale = values.get("body_mass_scale")
        friction = values.get("friction_scale", 1.0)
        if mass_scale is not None:
            scratch = self._scratch
            scratch.body_mass[:] = nominal["body_mass"]
            scratch.body_inertia[:] = nominal["body_inertia"]
            scratch.body_mass[self._bodies] *= mass_scale
            scratch.body_inertia[self._bodies] *= np.asarray(mass_scale)[:, None]
            mujoco.mj_setConst(scratch, self._scratch_data)
            for field in KNOB_FIELDS["body_mass_scale"]:
                views[field][i] = getattr(scratch, field)
        if "friction_scale" in values:
            views["geom_friction"][i] = nominal["geom_friction"]
            views["geom_friction"][i, :, 0] *= friction
        if "joint_damping_scale" in values:
            views["dof_damping"][i] = nominal["dof_damping"]
            views["dof_damping"][i, self._joint_dofs] *= values["joint_damping_scale"]
        if "contact_softness" in values:
            views["geom_solref"][i] = nominal["geom_solref"]
            views["geom_solref"][i, :, 0] *= values["contact_softness"]
        speeds, torques = self._nominal_motors
        self._motor_speeds[i] = speeds * values.get("motor_speed_scale", 1.0)
        self._motor_torques[i] = torques * values.get("motor_torque_scale", 1.0)
        if self.landing_rows is not None:
            from bipedal_mj import landing

            legs = (1.0, 1.0) if mass_scale is None else np.asarray(mass_scale)[_LOWER_LEGS]
            self.landing_rows[i] = landing.scaled_row(self._nominal_landing, legs, friction)
