"""The envs' settings: each default and each check written once, and ``TaskOptions``, the one
object that carries them from ``gymnasium.make`` down to the task and the physics.

Every keyword of ``gymnasium.make`` / ``gymnasium.make_vec`` and every ``reset`` option is
checked here, before anything is built, so a bad value raises a ``ValueError`` that names the
argument and what it may be, and no half-made env is left behind.
"""

from __future__ import annotations

import functools
import inspect
import math
import os
from collections.abc import Callable
from dataclasses import dataclass, fields
from numbers import Integral, Real
from pathlib import Path
from typing import Any

import numpy as np

from bipedal_mj.constants import INITIAL_RANDOM
from bipedal_mj.domain import KNOBS, RANGE_KEYWORDS, DomainRanges, check_range
from bipedal_mj.reward import RewardWeights
from bipedal_mj.terrain import Terrain, obstacle_chances, terrain_from
from bipedal_mj.tiles import N_OBSTACLE_TILES, WINDOW_AHEAD, WINDOW_BEHIND

# MuJoCo steps per control step: PlanarBiped-v1's (v0 took 5; the ids' version history).
FRAME_SKIP = 4
CONTACT_FLAGS = ("box2d", "touching")
STARTS = ("settled", "reset")
RESET_OPTIONS = ("push", "terrain")


@dataclass(frozen=True)
class TaskOptions:
    """What both envs take besides their own (rendering for the single env, the batch size
    and threads for the vector env), checked when made; see ``PlanarBipedEnv``'s table of
    arguments. The task and the physics take this object and read their settings from it."""

    hardcore: bool = False
    forward_reward_weight: float = RewardWeights.forward
    angle_penalty_weight: float = RewardWeights.angle
    ctrl_cost_weight: float = RewardWeights.ctrl
    fall_penalty: float = RewardWeights.fall
    terrain_roughness: float = 1.0
    obstacle_rate: float = 1.0
    obstacle_weights: dict[str, float] | None = None
    frame_skip: int = FRAME_SKIP
    contact_flag: str = "box2d"
    toi_landing: bool = False
    start: str = "settled"
    xml_file: str | os.PathLike | None = None
    # Domain randomization (bipedal_mj.domain): (low, high) per knob, drawn every episode.
    body_mass_scale_range: tuple | None = None  # (low, high), or one pair per body
    friction_scale_range: tuple[float, float] | None = None
    motor_torque_scale_range: tuple[float, float] | None = None
    motor_speed_scale_range: tuple[float, float] | None = None
    joint_damping_scale_range: tuple[float, float] | None = None
    contact_softness_range: tuple[float, float] | None = None
    push_range: tuple[float, float] | None = None
    terrain_roughness_range: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        check_bool("hardcore", self.hardcore)
        for name in ("forward_reward_weight", "angle_penalty_weight", "ctrl_cost_weight"):
            check_number(name, getattr(self, name))
        check_number("fall_penalty", self.fall_penalty)
        check_number("terrain_roughness", self.terrain_roughness, low=0.0)
        check_number("obstacle_rate", self.obstacle_rate, low=0.0, high=1.0)
        if self.obstacle_rate != 1.0 and not self.hardcore:
            raise ValueError("obstacle_rate is the hardcore courses' knob: give hardcore=True")
        if self.obstacle_weights is not None:
            if not isinstance(self.obstacle_weights, dict):
                raise ValueError(
                    "obstacle_weights must be a dict of obstacle kind to weight, got "
                    f"{type(self.obstacle_weights).__name__}"
                )
            obstacle_chances(self.obstacle_weights)  # ValueError on what it cannot draw
            if not self.hardcore:
                raise ValueError(
                    "obstacle_weights is the hardcore courses' knob: give hardcore=True"
                )
            object.__setattr__(self, "obstacle_weights", dict(self.obstacle_weights))
        check_int("frame_skip", self.frame_skip, low=1)
        check_bool("toi_landing", self.toi_landing)
        if self.start not in STARTS:
            raise ValueError(f"start must be one of {STARTS}, got {self.start!r}")
        if self.start == "reset" and not self.toi_landing:
            raise ValueError(
                'start="reset" needs toi_landing=True: Box2D\'s reset leaves the knees apart, '
                "which only knees that can open can hold"
            )
        if self.contact_flag not in CONTACT_FLAGS:
            raise ValueError(
                f"contact_flag must be one of {CONTACT_FLAGS}, got {self.contact_flag!r}"
            )
        if self.xml_file is not None:
            check_file("xml_file", self.xml_file)
        for knob in KNOBS:  # frozen: the checked (low, high) floats replace what was given
            keyword = f"{knob.name}_range"
            object.__setattr__(self, keyword, check_range(knob, getattr(self, keyword)))
        if self.terrain_roughness_range is not None and self.terrain_roughness != 1.0:
            raise ValueError(
                "give terrain_roughness or terrain_roughness_range, not both: the range draws "
                "each episode's roughness"
            )

    @classmethod
    def given(cls, owner: str, keywords: dict[str, Any]) -> TaskOptions:
        """The options an env constructor got as ``**keywords``, checked. A keyword that is
        none of them is a TypeError worded as Python's for an unknown argument of ``owner``
        (the constructor's name)."""
        for name in keywords:
            if name not in TASK_KEYWORDS:
                raise TypeError(f"{owner}() got an unexpected keyword argument {name!r}")
        return cls(**keywords)

    @functools.cached_property  # made once; the fields it reads were checked when made
    def domain(self) -> DomainRanges | None:
        """The randomized knobs' ranges, None when every knob is off."""
        return DomainRanges.from_keywords({k: getattr(self, k) for k in RANGE_KEYWORDS})

    @property
    def weights(self) -> RewardWeights:
        return RewardWeights(
            self.forward_reward_weight,
            self.angle_penalty_weight,
            self.ctrl_cost_weight,
            self.fall_penalty,
        )


TASK_KEYWORDS = tuple(f.name for f in fields(TaskOptions))


def takes_task_options(init: Callable[..., None]) -> Callable[..., None]:
    """Give an env constructor that takes the task's options as ``**options`` the signature
    that names them: its own parameters, then ``TaskOptions``' fields as keyword-only ones with
    their types and defaults (for ``help()``, ``inspect.signature`` and IDEs that ask the running
    interpreter; static checkers see ``**options``). Both envs'
    signatures come from here, so their keywords and defaults cannot drift apart."""
    own = inspect.signature(init)
    kept = [p for p in own.parameters.values() if p.kind is not p.VAR_KEYWORD]
    keyword = inspect.Parameter.KEYWORD_ONLY
    task = [
        inspect.Parameter(f.name, keyword, default=f.default, annotation=f.type)
        for f in fields(TaskOptions)
    ]
    init.__signature__ = own.replace(parameters=kept + task)  # type: ignore[attr-defined]
    return init


def check_bool(name: str, value: Any) -> None:
    # A non-empty string is truthy, so hardcore="no" would silently mean True.
    if not isinstance(value, bool | np.bool_):
        raise ValueError(f"{name} must be True or False, got {value!r}")


def check_number(
    name: str, value: Any, low: float | None = None, high: float | None = None
) -> None:
    if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    if low is not None and value < low:
        raise ValueError(f"{name} must be >= {low}, got {value!r}")
    if high is not None and value > high:
        raise ValueError(f"{name} must be <= {high}, got {value!r}")


def check_int(name: str, value: Any, low: int) -> None:
    if isinstance(value, bool) or not isinstance(value, Integral) or value < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")


def check_file(name: str, value: Any) -> None:
    if not isinstance(value, str | os.PathLike) or not Path(value).is_file():
        raise ValueError(f"{name} must be the path of an existing file, got {value!r}")


def check_push(push: Any) -> float | None:
    """A reset's ``push`` option: None (Box2D's random draw) or a number in Box2D's range."""
    if push is None:
        return None
    check_number("reset option 'push'", push)
    if abs(push) > INITIAL_RANDOM:
        raise ValueError(
            f"reset option 'push' must be in [-{INITIAL_RANDOM:g}, {INITIAL_RANDOM:g}] (Box2D's "
            f"range, where the start state is tabulated), got {push!r}"
        )
    return float(push)


def check_reset_options(options: dict | None, hardcore: bool, n: int | None = None):
    """``(push, terrains)`` from a reset's options. ``terrains`` is None (draw every course) or,
    for ``n`` envs (None: the single env), one ``Terrain`` or None per env."""
    options = {} if options is None else options
    if not isinstance(options, dict):
        raise ValueError(f"reset options must be a dict or None, got {type(options).__name__}")
    unknown = set(options) - set(RESET_OPTIONS)
    if unknown:
        raise ValueError(
            f"unknown reset option(s) {sorted(unknown)}; the options are {list(RESET_OPTIONS)}"
        )
    push = check_push(options.get("push"))
    given = options.get("terrain")
    if given is None:
        return push, None
    if n is None:
        given = [given]
    elif not isinstance(given, list | tuple) or len(given) != n:
        raise ValueError(
            f"reset option 'terrain' of a vector env must be a list of {n} courses (or None "
            f"for a drawn one), got {type(given).__name__}"
        )
    terrains = [None if t is None else _checked_terrain(t, hardcore) for t in given]
    return push, terrains


def _checked_terrain(value: Any, hardcore: bool) -> Terrain:
    terrain = terrain_from(value, "reset option 'terrain'")
    boxes = terrain.boxes[np.argsort(terrain.boxes[:, 0], kind="stable")]
    if len(boxes) and not hardcore:
        raise ValueError(
            f"reset option 'terrain' has {len(boxes)} obstacle boxes, but this env was made "
            "without hardcore=True and has no room for them"
        )
    # The tile window slides over boxes in x order, so they must not overlap along x ...
    if (boxes[1:, 0] < boxes[:-1, 2]).any():
        raise ValueError("reset option 'terrain': obstacle boxes must not overlap along x")
    # ... and no more of them may lie within the window than it has tiles for.
    span = WINDOW_BEHIND + WINDOW_AHEAD
    crowded = max(
        (int(((boxes[:, 2] >= end) & (boxes[:, 0] <= end + span)).sum()) for end in boxes[:, 2]),
        default=0,
    )
    if crowded > N_OBSTACLE_TILES:
        raise ValueError(
            f"reset option 'terrain': {crowded} obstacle boxes lie within {span:.1f} of each "
            f"other, more than the {N_OBSTACLE_TILES} that the walker's surroundings can hold"
        )
    return terrain
