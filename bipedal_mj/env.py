"""``PlanarBiped-v0``: Gymnasium's BipedalWalker-v3 task on the MuJoCo walker."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from bipedal_mj.constants import FPS, INITIAL_RANDOM, TERRAIN_END_X
from bipedal_mj.observation import HIGH, LOW, observe
from bipedal_mj.physics import BipedPhysics, Readings
from bipedal_mj.reward import REWARD_TERMS, RewardWeights, reward_terms
from bipedal_mj.terrain import generate_terrain


class PlanarBipedEnv(gym.Env):
    """BipedalWalker-v3 rebuilt on MuJoCo: same observation, action, reward and episode end.

    A planar hull with two legs of two segments each walks along a procedural course. Code
    written for Gymnasium's Box2D ``BipedalWalker-v3`` runs on it unchanged; the same seed gives
    the same course and the same initial push as there.

    ## Action space

    ``Box(-1, 1, (4,), float32)``. Each value drives one joint motor as Box2D's does: target speed
    ``SPEED * sign(a)`` with torque up to ``80 * |a|``. Out-of-range values are clipped; NaN,
    infinite values or a wrong shape raise ``ValueError`` and nothing is stepped.

    | index | joint | target speed (rad/s) |
    |-------|-------|----------------------|
    | 0 | hip 1 | 4 |
    | 1 | knee 1 | 6 |
    | 2 | hip 2 | 4 |
    | 3 | knee 2 | 6 |

    ## Observation space

    ``Box(24,)`` float32, Box2D's bounds, values and scalings:

    | index | value | scaling |
    |-------|-------|---------|
    | 0 | hull angle (counter-clockwise) | rad |
    | 1 | hull angular velocity | 2 / FPS |
    | 2 | hull x velocity (centre of mass) | 0.3 * (600 / 30) / FPS |
    | 3 | hull y velocity (centre of mass) | 0.3 * (400 / 30) / FPS |
    | 4, 9 | hip 1, hip 2 angle | rad |
    | 5, 10 | hip 1, hip 2 speed | 1 / 4 |
    | 6, 11 | knee 1, knee 2 angle + 1 | rad |
    | 7, 12 | knee 1, knee 2 speed | 1 / 6 |
    | 8, 13 | lower leg 1, 2 touches the ground | 0 or 1 |
    | 14-23 | lidar, ray i at 1.5 i / 10 rad from straight down, forward | fraction of 160/30 |

    ## Rewards

    ``shaping = forward_reward_weight * x - angle_penalty_weight * |hull angle|``; the reward is the
    change of shaping minus ``ctrl_cost_weight * sum(|a|)``. A fall (the hull touches the ground)
    or walking off the start (x < 0) gives ``fall_penalty`` instead. ``info`` has each term:
    ``reward_forward``, ``reward_angle``, ``reward_ctrl``, ``reward_fall``; they add up to the
    reward. It also has ``x_position``, ``x_velocity``, ``fallen`` and ``diverged``.

    ## Starting state

    The start pad, in the state Box2D's walker has after its reset (legs settled onto the hull),
    with Box2D's random horizontal push on the hull (uniform in [-5, 5]; ``reset(options=
    {"push": f})`` sets it).

    ## Episode end

    Terminates on a fall, on x < 0, on reaching the far end of the course, or if the simulation
    ever diverges (``info["diverged"]``). Truncation comes from registration: 1600 steps
    (``PlanarBipedHardcore-v0``: 2000).

    ## Arguments

    | argument | default | meaning |
    |----------|---------|---------|
    | ``render_mode`` | ``None`` | ``"rgb_array"`` (offscreen) or ``"human"`` (viewer) |
    | ``hardcore`` | ``False`` | stumps, stairs and pits |
    | ``forward_reward_weight`` | ``130 / 30`` | reward per unit of forward travel |
    | ``angle_penalty_weight`` | ``5.0`` | shaping cost per radian of hull tilt |
    | ``ctrl_cost_weight`` | ``0.028`` | cost per unit of \\|action\\|, per step (0.00035 * 80) |
    | ``fall_penalty`` | ``-100.0`` | reward of the step that falls |
    | ``terrain_roughness`` | ``1.0`` | grass bumpiness; 1 is Box2D's, 0 flat |
    | ``frame_skip`` | ``5`` | MuJoCo steps per control step (50 control steps a second) |
    | ``contact_flag`` | ``"box2d"`` | ``"box2d"``: Box2D's listener (off when any contact ends) |
    |  |  | ``"touching"``: 1 exactly while the lower leg touches |
    | ``width``, ``height`` | ``600``, ``400`` | frame size of ``rgb_array`` |
    | ``draw_lidar`` | ``True`` | draw the lidar rays in frames |
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": FPS}
    # reset() rebuilds every piece of state (tests/test_env.py checks it bit for bit), so the
    # agents' exact-replay wrapper can reuse one instance across episodes.
    reset_is_history_free = True

    def __init__(
        self,
        render_mode: str | None = None,
        hardcore: bool = False,
        forward_reward_weight: float = RewardWeights.forward,
        angle_penalty_weight: float = RewardWeights.angle,
        ctrl_cost_weight: float = RewardWeights.ctrl,
        fall_penalty: float = RewardWeights.fall,
        terrain_roughness: float = 1.0,
        frame_skip: int = 5,
        contact_flag: str = "box2d",
        width: int = 600,
        height: int = 400,
        draw_lidar: bool = True,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']} or None, "
                f"got {render_mode!r}"
            )
        self.render_mode = render_mode
        self.hardcore = hardcore
        self.weights = RewardWeights(
            forward_reward_weight, angle_penalty_weight, ctrl_cost_weight, fall_penalty
        )
        self.terrain_roughness = terrain_roughness
        self.physics = BipedPhysics(frame_skip, hardcore, contact_flag)
        self.action_space = spaces.Box(-1.0, 1.0, (4,), dtype=np.float32)
        self.observation_space = spaces.Box(LOW, HIGH, dtype=np.float32)
        self._width, self._height, self._draw_lidar = width, height, draw_lidar
        self._view = None
        self._viewer = None
        self._lidar = np.ones(10)
        self._prev_x = 0.0
        self._prev_angle = 0.0
        self._last_obs: np.ndarray | None = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        terrain = generate_terrain(self.np_random, self.hardcore, self.terrain_roughness)
        push = self.np_random.uniform(-INITIAL_RANDOM, INITIAL_RANDOM)  # Box2D's next draw
        if options and "push" in options:
            push = float(options["push"])
        self.physics.reset(terrain, push)
        obs, readings = self._observe()
        self._prev_x, self._prev_angle = readings.x, readings.angle
        if self.render_mode == "human":
            self.render()
        return obs, self._info(readings, fallen=False, diverged=False)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._last_obs is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        action = _checked_action(action)
        events = self.physics.step(action)
        if events.diverged:
            # The state is meaningless; end here rather than hand NaN or a teleport to the agent.
            info = {"x_position": self._prev_x, "x_velocity": 0.0, "fallen": False}
            info.update(diverged=True, **dict.fromkeys(REWARD_TERMS, 0.0))
            return self._last_obs.copy(), 0.0, True, False, info
        obs, readings = self._observe()
        x, angle = readings.x, readings.angle
        fallen = events.hull_contact or x < 0
        terms = reward_terms(self.weights, x, self._prev_x, angle, self._prev_angle, action, fallen)
        self._prev_x, self._prev_angle = x, angle
        reward = sum(terms.values())
        terminated = fallen or x > TERRAIN_END_X
        info = self._info(readings, fallen=fallen, diverged=False)
        info.update(terms)
        if self.render_mode == "human":
            self.render()
        return obs, float(reward), bool(terminated), False, info

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn(
                'render() needs a render_mode, e.g. gymnasium.make("PlanarBiped-v0", '
                'render_mode="rgb_array")'
            )
            return None
        if self.render_mode == "human":
            return self._render_human()
        if self._view is None:
            from bipedal_mj.rendering import SideView

            self._view = SideView(self.physics, self._width, self._height, self._draw_lidar)
        return self._view.render(self._lidar)

    def close(self) -> None:
        if self._view is not None:
            self._view.close()
            self._view = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    def _render_human(self) -> None:
        if self._viewer is None:
            import mujoco.viewer

            self._viewer = mujoco.viewer.launch_passive(self.physics.model, self.physics.data)
        self._viewer.sync()

    def _observe(self) -> tuple[np.ndarray, Readings]:
        readings = self.physics.readings()
        self._lidar = self.physics.lidar()
        self._last_obs = observe(readings, self.physics.leg_contacts, self._lidar)
        return self._last_obs, readings

    @staticmethod
    def _info(readings: Readings, fallen: bool, diverged: bool) -> dict[str, Any]:
        return {
            "x_position": readings.x,
            "x_velocity": readings.vx,
            "fallen": bool(fallen),
            "diverged": diverged,
        }


def _checked_action(action: Any) -> np.ndarray:
    """The action as 4 float64 values in [-1, 1]; raises ValueError on a wrong shape or NaN."""
    try:
        a = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise ValueError(f"action must be 4 numbers, got {action!r}") from err
    if a.shape != (4,):
        raise ValueError(f"action must have shape (4,), got shape {a.shape}")
    if not np.isfinite(a).all():  # checked before anything is stepped
        raise ValueError(f"action must be finite, got {a.tolist()}")
    return a.clip(-1.0, 1.0)
