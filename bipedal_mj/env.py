"""``PlanarBiped-v1``: Gymnasium's BipedalWalker-v3 task on the MuJoCo walker."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from bipedal_mj.constants import FPS
from bipedal_mj.observation import observation_space
from bipedal_mj.options import (
    TaskOptions,
    check_bool,
    check_int,
    check_reset_options,
    takes_task_options,
)
from bipedal_mj.task import ACTION_SHAPE, BipedTask, TaskEnv, action_space, check_actions
from bipedal_mj.terrain import Terrain


class PlanarBipedEnv(TaskEnv, gym.Env):
    """BipedalWalker-v3 rebuilt on MuJoCo: same observation, action, reward and episode end.

    A planar hull with two legs of two segments each walks along a procedural course. Code
    written for Gymnasium's Box2D ``BipedalWalker-v3`` runs on it unchanged; the same seed gives
    the same course and the same initial push as there (at the default ``terrain_roughness``
    and ``obstacle_rate``). It pickles and deep-copies: the copy
    goes on exactly where the original stands (walker, course, generator; it makes its own
    renderer).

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
    reward. It also has ``x_position``, ``x_velocity``, ``fallen`` and ``diverged``; with domain
    randomization on, a reset's ``info`` has each knob's drawn value under its name
    (``friction_scale``, ``body_mass_scale``, ...).

    ## Starting state

    The start pad, in the state Box2D's walker has after its reset (legs settled onto the hull),
    with Box2D's random horizontal push on the hull (uniform in [-5, 5]).

    | reset option | meaning |
    |--------------|---------|
    | ``"push"`` | the push, a number in [-5, 5], instead of the drawn one |
    | ``"terrain"`` | a course to run instead of a drawn one: ``env.unwrapped.terrain`` after a |
    |  | reset (a ``Terrain``; ``.save(path)`` / ``bipedal_mj.terrain.load_terrain(path)``) |
    |  | or its ``as_dict()``; the push is still drawn unless given |

    Bad keyword arguments and reset options raise ``ValueError`` naming the argument and what
    it may be, before anything is built or reset.

    ## Episode end

    Terminates on a fall, on x < 0, on reaching the far end of the course, or if the simulation
    ever diverges (``info["diverged"]``). Truncation comes from registration: 1600 steps
    (``PlanarBipedHardcore-v1``: 2000).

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
    | ``obstacle_rate`` | ``1.0`` | hardcore: the chance a grass stretch ends in an obstacle; |
    |  |  | 1 is Box2D's course, lower for a curriculum |
    | ``obstacle_weights`` | ``None`` | hardcore: each obstacle kind's chance times a weight, |
    |  |  | e.g. ``{"high stump": 4}`` (kinds: ``bipedal_mj.terrain.OBSTACLE_KINDS``); |
    |  |  | None is Box2D's draw |
    | ``frame_skip`` | ``4`` | MuJoCo steps per control step (50 control steps a second; v0: 5) |
    | ``contact_flag`` | ``"box2d"`` | ``"box2d"``: Box2D's listener (on within a landing's step, |
    |  |  | off when any contact ends); ``"touching"``: touched at the step's start |
    | ``toi_landing`` | ``False`` | Box2D's landing (``bipedal_mj.landing``): knees that can come |
    |  |  | apart, and a lower leg that lands stopped by its contact alone |
    |  |  | (``PlanarBiped-v2``'s, ``docs/versions.md``) |
    | ``start`` | ``"settled"`` | ``"settled"``: Box2D's state one step after its reset returns |
    |  |  | (legs settled); ``"reset"``: where its reset returns, knees still apart, so that |
    |  |  | ``reset()`` gives Box2D's observation (needs ``toi_landing``) |
    | ``xml_file`` | ``None`` | the walker's MJCF instead of ``envs/planar_biped.xml``: a copy |
    |  |  | with changes that keeps its names and layout; it starts in the start state |
    |  |  | tabulated for the shipped file; results on it are of no registered id |
    | ``body_mass_scale_range`` | ``None`` | domain randomization (``bipedal_mj.domain``), each |
    |  |  | knob ``(low, high)``, drawn per episode: each body's mass and inertia |
    |  |  | scale (or one pair per body: hull, upper 1, lower 1, upper 2, lower 2) |
    | ``friction_scale_range`` | ``None`` | scale of the ground contacts' friction |
    | ``motor_torque_scale_range`` | ``None`` | scale of the motors' torque limit (80) |
    | ``motor_speed_scale_range`` | ``None`` | scale of the motors' target speeds (4, 6) |
    | ``joint_damping_scale_range`` | ``None`` | scale of the hips' and knees' damping |
    | ``contact_softness_range`` | ``None`` | scale of the contacts' time constant (> 1 softer) |
    | ``push_range`` | ``None`` | the hull's initial push, in [-50, 50] (Box2D's: [-5, 5]) |
    | ``terrain_roughness_range`` | ``None`` | the grass's bumpiness, instead of |
    |  |  | ``terrain_roughness`` |
    | ``width``, ``height`` | ``600``, ``400`` | frame size of ``rgb_array`` |
    | ``draw_lidar`` | ``True`` | draw the lidar rays in frames |

    ## Version history

    From 2026-12-15 on, a change of dynamics, observation or reward gets a new id and results
    name the id they came from; an older id keeps its dynamics (``bipedal_mj.registration``).
    The two changes listed under v0 came before that rule and kept v0; results from before
    them are marked with their date.

    - v2 (2026-12-20; ``PlanarBipedHardcore-v2`` likewise; registered, **not** the default):
      v1 with ``toi_landing=True``, Box2D's landing by Box2D's mechanism. Better, on the test
      seeds: the one-step knee-speed error at landings (4.17 -> 2.49 rad/s; all 14 quantities
      1.22 -> 0.91, none worse by more than 4 %); the heuristic walker walks as on Box2D with
      Box2D's own step split into substeps. Worse: against Box2D as shipped the heuristic
      falls more (0.90 against 0.77; v1 0.59) and earns less (return t -13.8; v1 +3.4), errors
      grow faster over ten open-loop steps (vy 0.287 against 0.145), and it steps 0.7-0.8x as
      fast. v1 stays the default; the measurements: docs/versions.md.
    - v1 (2026-12-15; ``PlanarBipedHardcore-v1`` likewise): four MuJoCo substeps a control
      step instead of five, the model and its fitted parameters unchanged (the v0 ids are
      registered with ``frame_skip=5``), for 5-25 % more env steps a second. Against Box2D,
      better: 7 of the 14 one-step errors, and the heuristic walker's fall rate on the
      reporting seeds 1000-1999 (z -8.96; v0 -9.88). Worse: five one-step errors
      (vx 0.0279 -> 0.0283 and the joint speeds, up to 6.7 %), the held-out one-step cost
      (1.2801 -> 1.2942), open-loop sequences parting earlier (9 of 14), the 20-seed fall rate
      (0.55 against Box2D's 0.85, outside its spread; v0 0.70, within), hardcore knee 2 speed
      without obstacle contact (0.502 -> 0.604), the heuristic's return on the reporting seeds
      (t +3.37; v0 +2.57). Both fail return and fall rate there (docs/versions.md).
    - v0 (2026-12-12 on): motors as Box2D's velocity constraints (a frictionloss tendon to a
      rotor spun at the target speed), landings flagged within their step, contact parameters
      fitted to Box2D's one-step transitions. Until 2026-12-12 the same id had velocity servos
      (revision 08c74f0); results from before that date are of that model. On 2026-12-15 the
      hardcore lidar began to see the obstacles as Box2D's does (it had mixed up their edges):
      hardcore results from before that date are of a blind lidar.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": FPS}

    @takes_task_options  # the table's rows hardcore .. xml_file are TaskOptions' fields
    def __init__(
        self,
        render_mode: str | None = None,
        *,
        width: int = 600,
        height: int = 400,
        draw_lidar: bool = True,
        **options: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']} or None, "
                f"got {render_mode!r}"
            )
        check_int("width", width, low=1)
        check_int("height", height, low=1)
        check_bool("draw_lidar", draw_lidar)
        self.options = TaskOptions.given(f"{type(self).__name__}.__init__", options)
        self.render_mode = render_mode
        self.task = BipedTask(self.options, 1)
        self.action_space = action_space()
        self.observation_space = observation_space()
        self._width, self._height, self._draw_lidar = width, height, draw_lidar
        self._view = None
        self._viewer = None
        self._needs_reset = True

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        push, terrains = check_reset_options(options, self.options.hardcore)
        super().reset(seed=seed)
        obs, info = self.task.reset(np.array([0]), [self.np_random], [push], terrains)
        self._needs_reset = False
        if self.render_mode == "human":
            self.render()
        return obs[0], _first(info)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._needs_reset:
            raise gym.error.ResetNeeded("call reset() before step()")
        actions = check_actions(action, ACTION_SHAPE)[None]
        obs, reward, terminated, info = self.task.step(actions)
        if self.render_mode == "human":
            self.render()
        return obs[0], float(reward[0]), bool(terminated[0]), False, _first(info)

    @property
    def terrain(self) -> Terrain | None:
        """This episode's course (None before the first reset): save it with ``.save(path)``,
        replay it with ``reset(options={"terrain": terrain})``."""
        return self.physics.terrains[0]

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn(
                'render() needs a render_mode, e.g. gymnasium.make("PlanarBiped-v1", '
                'render_mode="rgb_array")'
            )
            return None
        if self.render_mode == "human":
            return self._render_human()
        if self._view is None:
            from bipedal_mj.rendering import SideView

            self._view = SideView(self.physics, self._width, self._height, self._draw_lidar)
        return self._view.render(self.task.lidar[0])

    def close(self) -> None:
        if self._view is not None:
            self._view.close()
            self._view = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    def __getstate__(self) -> dict[str, Any]:
        # The renderer and the viewer hold GL contexts and a window, which do not pickle: a
        # copy makes its own at its first render. The task pickles itself (BipedPhysics).
        state = self.__dict__.copy()
        state.pop("_viewer_data", None)
        return state | {"_view": None, "_viewer": None}

    def _render_human(self) -> None:
        import mujoco
        import mujoco.viewer

        if self._viewer is None:
            self._viewer_data = mujoco.MjData(self.physics.model)
            self._viewer = mujoco.viewer.launch_passive(self.physics.model, self._viewer_data)
        live = self.physics.data(0)
        self._viewer_data.qpos[:], self._viewer_data.mocap_pos[:] = live.qpos, live.mocap_pos
        self._viewer_data.mocap_quat[:] = live.mocap_quat
        mujoco.mj_forward(self.physics.model, self._viewer_data)
        self._viewer.sync()


def _first(info: dict[str, np.ndarray]) -> dict[str, Any]:
    """The first walker's entries of a batched info: Python scalars, or arrays for values that
    are arrays per walker (``body_mass_scale``)."""
    return {key: value.item(0) if value.ndim == 1 else value[0] for key, value in info.items()}
