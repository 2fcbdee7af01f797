"""BipedalWalker-v3's task on ``n`` walkers at once: actions in, observations and rewards out.

Both the single env (``bipedal_mj.env``, n = 1) and the native vector env
(``bipedal_mj.vector``) are thin Gymnasium shells around this, so they compute the same thing.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from bipedal_mj.constants import INITIAL_RANDOM, TERRAIN_END_X
from bipedal_mj.observation import observe
from bipedal_mj.physics import BipedPhysics
from bipedal_mj.reward import REWARD_TERMS, RewardWeights, reward_terms
from bipedal_mj.terrain import Terrain, generate_terrain

ACTION_SHAPE = (4,)  # hip 1, knee 1, hip 2, knee 2


class BipedTask:
    """Resets, steps and scores ``physics.n`` walkers.

    Args:
        physics: the walkers.
        weights: reward weights and fall penalty.
        hardcore: draw hardcore courses (stumps, stairs, pits).
        terrain_roughness: grass bumpiness; 1 is Box2D's, 0 flat.
    """

    def __init__(
        self,
        physics: BipedPhysics,
        weights: RewardWeights,
        hardcore: bool,
        terrain_roughness: float,
    ) -> None:
        self.physics = physics
        self.weights = weights
        self.hardcore = hardcore
        self.terrain_roughness = terrain_roughness
        n = physics.n
        self._prev_x = np.zeros(n)
        self._prev_angle = np.zeros(n)
        self.last_obs = np.zeros((n, 24), dtype=np.float32)
        self.lidar = np.ones((n, 10))

    def reset(
        self,
        ids: np.ndarray,
        rngs: list[np.random.Generator],
        pushes: list[float | None],
        terrains: list[Terrain | None] | None = None,
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """New courses and start states for walkers ``ids``, drawn from their ``rngs``; a course
        given in ``terrains`` is run instead of the drawn one."""
        courses, drawn = [], []
        for k, (rng, push) in enumerate(zip(rngs, pushes, strict=True)):
            # Drawn even when a course is given, so the push that follows is the one this seed
            # draws: a course replayed with its seed replays its episode.
            course = generate_terrain(rng, self.hardcore, self.terrain_roughness)
            given = None if terrains is None else terrains[k]
            courses.append(course if given is None else given)
            box2d_push = rng.uniform(-INITIAL_RANDOM, INITIAL_RANDOM)  # Box2D's next draw
            drawn.append(box2d_push if push is None else push)
        self.physics.reset(ids, courses, drawn)
        obs, readings = self._observe(ids)
        self._prev_x[ids], self._prev_angle[ids] = readings.x, readings.angle
        n = len(ids)
        info = {"x_position": readings.x, "x_velocity": readings.vx}
        info.update(fallen=np.zeros(n, dtype=bool), diverged=np.zeros(n, dtype=bool))
        return obs, info

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
        """Step every walker under ``actions`` (n, 4), already checked and clipped."""
        events = self.physics.step(actions)
        previous = self.last_obs.copy()
        obs, readings = self._observe(np.arange(self.physics.n))
        x, angle = readings.x, readings.angle
        fallen = events.hull_contact | (x < 0)
        prev_x, prev_angle = self._prev_x, self._prev_angle
        terms = reward_terms(self.weights, x, prev_x, angle, prev_angle, actions, fallen)
        self._prev_x, self._prev_angle = x, angle
        reward = sum(terms[k] for k in REWARD_TERMS)
        terminated = fallen | (x > TERRAIN_END_X)
        info: dict[str, Any] = {"x_position": x, "x_velocity": readings.vx, "fallen": fallen}
        info["diverged"] = events.diverged
        info.update(terms)
        if events.diverged.any():
            # The state is meaningless; end there rather than hand NaN or a teleport on.
            bad = events.diverged
            obs[bad] = previous[bad]
            reward = np.where(bad, 0.0, reward)
            terminated = terminated | bad
            info["fallen"] = fallen & ~bad
            for key in REWARD_TERMS:
                info[key] = np.where(bad, 0.0, terms[key])
        return obs, reward, terminated, info

    def get_state(self) -> dict:
        return {
            "physics": self.physics.get_state(),
            "prev": (self._prev_x.copy(), self._prev_angle.copy()),
            "obs": (self.last_obs.copy(), self.lidar.copy()),
        }

    def set_state(self, state: dict) -> None:
        self.physics.set_state(state["physics"])
        self._prev_x, self._prev_angle = (a.copy() for a in state["prev"])
        self.last_obs, self.lidar = (a.copy() for a in state["obs"])

    def _observe(self, ids: np.ndarray):
        readings = self.physics.readings(ids)
        self.lidar[ids] = self.physics.lidar(ids)
        obs = observe(readings, self.physics.leg_contacts[ids], self.lidar[ids])
        self.last_obs[ids] = obs
        return obs, readings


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
    if not np.isfinite(a).all():  # checked before anything is stepped
        raise ValueError(f"action must be finite, got {a.tolist()}")
    return a.clip(-1.0, 1.0)
