"""BipedalWalker-v3's task on ``n`` walkers at once: actions in, observations and rewards out.

Both the single env (``bipedal_mj.env``, n = 1) and the native vector env
(``bipedal_mj.vector``) are thin Gymnasium shells around this, so they compute the same thing.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from bipedal_mj import kernels
from bipedal_mj.constants import N_LIDAR, TERRAIN_END_X
from bipedal_mj.domain import domain_rng
from bipedal_mj.lidar import RAYS
from bipedal_mj.observation import LAYOUT, OBS_SIZE, observe
from bipedal_mj.options import TaskOptions
from bipedal_mj.physics import BipedPhysics
from bipedal_mj.reward import REWARD_TERMS, weight_array
from bipedal_mj.terrain import Terrain, draw_reset

ACTION_SHAPE = (4,)  # hip 1, knee 1, hip 2, knee 2
# The fixed numbers of a step's readout (kernels.outcomes): Box2D's rays, scalings, course end.
STEP_RULES = kernels.plain(kernels.StepRules(RAYS, LAYOUT, TERRAIN_END_X))


class BipedTask:
    """Resets, steps and scores ``n`` walkers, made with ``options``.

    Of ``options`` it reads the reward weights and the courses' settings (``hardcore``: stumps,
    stairs and pits; ``terrain_roughness``; ``obstacle_rate``, ``obstacle_weights``); its
    ``physics`` reads the rest.

    Args:
        options: the task's settings, checked when they were made.
        n: number of walkers (>= 1).
        nthread: threads stepping the walkers (0: all cores).
    """

    def __init__(self, options: TaskOptions, n: int = 1, nthread: int = 1) -> None:
        self.options = options
        self._domain = options.domain
        self.physics = BipedPhysics(options, n, nthread)
        self._prev_x = np.zeros(n)
        self._prev_angle = np.zeros(n)
        # Its arrays are only ever written into, so the plain tuple made once stays right.
        self._scoring = kernels.plain(
            kernels.Scoring(weight_array(options.weights), self._prev_x, self._prev_angle)
        )
        self.last_obs = np.zeros((n, OBS_SIZE), dtype=np.float32)
        self.lidar = np.ones((n, N_LIDAR))

    def reset(
        self,
        ids: np.ndarray,
        rngs: list[np.random.Generator],
        pushes: list[float | None],
        terrains: list[Terrain | None] | None = None,
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """New courses and start states for walkers ``ids``, drawn from their ``rngs``; a course
        given in ``terrains`` is run instead of the drawn one."""
        courses, drawn, domains = [], [], []
        hardcore, roughness = self.options.hardcore, self.options.terrain_roughness
        obstacle_rate, obstacle_weights = self.options.obstacle_rate, self.options.obstacle_weights
        for k, (rng, push) in enumerate(zip(rngs, pushes, strict=True)):
            # Drawn from a generator of their own (bipedal_mj.domain.domain_rng), so the course
            # and push a seed draws next stay the plain env's.
            values = {} if self._domain is None else self._domain.draw(domain_rng(rng))
            # Drawn even when a course is given, so the push that follows is the one this seed
            # draws: a course replayed with its seed replays its episode.
            course, box2d_push = draw_reset(
                rng,
                hardcore,
                values.get("terrain_roughness", roughness),
                obstacle_rate,
                obstacle_weights,
            )
            given = None if terrains is None else terrains[k]
            courses.append(course if given is None else given)
            drawn.append(values.get("push", box2d_push) if push is None else push)
            if "push" in values:  # a reset's "push" option overrides the draw
                values["push"] = drawn[-1]
            domains.append(values)
        self.physics.reset(ids, courses, drawn, domains if self._domain else None)
        obs, readings = self._observe(ids)
        self._prev_x[ids], self._prev_angle[ids] = readings.x, readings.angle
        n = len(ids)
        info = {"x_position": readings.x, "x_velocity": readings.vx}
        info.update(fallen=np.zeros(n, dtype=bool), diverged=np.zeros(n, dtype=bool))
        if self._domain is not None:  # each knob's draws, under its name
            info.update({name: np.array([v[name] for v in domains]) for name in domains[0]})
        return obs, info

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
        """Step every walker under ``actions`` (n, 4), already checked and clipped."""
        physics, n = self.physics, self.physics.n
        events = physics.step(actions)
        readings = np.empty((n, kernels.N_READINGS))
        obs = np.empty((n, OBS_SIZE), dtype=np.float32)
        terms, reward = np.empty((n, len(REWARD_TERMS))), np.empty(n)
        fallen, terminated = np.empty(n, dtype=bool), np.empty(n, dtype=bool)
        # Named, then plain: numba types a plain tuple faster (tuple() of a NamedTuple is C).
        out = tuple(kernels.Outcomes(readings, self.lidar, obs, terms, reward, fallen, terminated))
        kernels.outcomes(
            physics.walkers, STEP_RULES, self._scoring, actions, events.hull_contact, out
        )
        info: dict[str, Any] = {
            "x_position": readings[:, kernels.X], "x_velocity": readings[:, kernels.VX],
            "fallen": fallen, "diverged": events.diverged,
            **dict(zip(REWARD_TERMS, terms.T, strict=True)),
        }  # fmt: skip
        if events.any_diverged:
            # The state is meaningless; end there rather than hand NaN or a teleport on.
            bad = events.diverged
            obs[bad] = self.last_obs[bad]
            reward[bad] = 0.0
            terminated |= bad
            fallen &= ~bad
            terms[bad] = 0.0
        self.last_obs = obs.copy()
        return obs, reward, terminated, info

    def get_state(self) -> dict:
        return {
            "physics": self.physics.get_state(),
            "prev": (self._prev_x.copy(), self._prev_angle.copy()),
            "obs": (self.last_obs.copy(), self.lidar.copy()),
        }

    def set_state(self, state: dict) -> None:
        self.physics.set_state(state["physics"])
        self._prev_x[:], self._prev_angle[:] = state["prev"]
        self.last_obs, self.lidar = (a.copy() for a in state["obs"])

    def _observe(self, ids: np.ndarray):
        readings = self.physics.readings(ids)
        self.lidar[ids] = self.physics.lidar(ids)
        obs = observe(readings, self.physics.leg_contacts[ids], self.lidar[ids])
        self.last_obs[ids] = obs
        return obs, readings


class TaskEnv:
    """What the single and the vector env share of the task they wrap (a mixin of both)."""

    options: TaskOptions
    task: BipedTask

    @property
    def physics(self) -> BipedPhysics:
        """The walkers' simulation: one in the single env, ``num_envs`` in the vector env."""
        return self.task.physics

    @property
    def hardcore(self) -> bool:
        """Whether the courses have hardcore's obstacles (Box2D's env has this attribute)."""
        return self.options.hardcore


def action_space() -> spaces.Box:
    """One walker's action space: the 4 motors in [-1, 1] (a new object, as spaces hold a
    generator)."""
    return spaces.Box(-1.0, 1.0, ACTION_SHAPE, dtype=np.float32)


def check_actions(actions: Any, shape: tuple[int, ...]) -> np.ndarray:
    """Actions as float64 clipped to [-1, 1]; ValueError on a wrong shape, NaN or infinity."""
    try:
        a = np.asarray(actions, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise ValueError(f"action must be numbers of shape {shape}, got {actions!r}") from err
    if a.shape != shape:
        raise ValueError(f"action must have shape {shape}, got shape {a.shape}")
    clipped = np.empty(shape)
    if not kernels.clip_if_finite(a.reshape(-1), clipped.reshape(-1)):  # before any step
        raise ValueError(f"action must be finite, got {a.tolist()}")
    return clipped
