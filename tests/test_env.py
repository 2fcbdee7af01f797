"""PlanarBiped-v1 against the BipedalWalker-v3 interface and the physics it claims."""

import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from bipedal_mj.constants import (
    INIT_X,
    INITIAL_RANDOM,
    LIDAR_RANGE,
    TERRAIN_END_X,
    TERRAIN_STEP,
)
from bipedal_mj.observation import OBS_NAMES
from bipedal_mj.terrain import Terrain, generate_terrain
from tests.conftest import requires_box2d

ZERO = np.zeros(4, dtype=np.float32)


def make(**kwargs) -> gym.Env:
    return gym.make("PlanarBiped-v1", **kwargs)


def rollout(env, seed, steps, actions=None):
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = [np.append(obs, 0.0)]
    for t in range(steps):
        a = rng.uniform(-1, 1, 4) if actions is None else actions[t]
        obs, r, term, trunc, _ = env.step(a)
        out.append(np.append(obs, r))
        if term or trunc:
            break
    return out


def test_check_env_passes_without_warnings():
    env = make().unwrapped
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, skip_render_check=True)
    messages = [str(w.message) for w in caught]
    assert messages == [], messages


def test_spaces_match_bipedal_walker():
    env = make()
    assert env.observation_space.shape == (24,)
    assert env.observation_space.dtype == np.float32
    assert env.action_space == gym.spaces.Box(-1, 1, (4,), np.float32)
    assert env.spec.max_episode_steps == 1600
    assert len(OBS_NAMES) == 24
    hard = gym.make("PlanarBipedHardcore-v1")
    assert hard.spec.max_episode_steps == 2000 and hard.unwrapped.hardcore


def test_random_rollouts_stay_finite_and_in_bounds():
    env = make()
    space = env.observation_space
    for seed in range(3):
        for obs in rollout(env, seed, 400):
            assert np.isfinite(obs).all()
            assert space.contains(obs[:24].astype(np.float32)), obs


def test_extreme_actions_never_diverge_or_warn(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo logs every warning to MUJOCO_LOG.TXT in the cwd
    env = make().unwrapped
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    for _ in range(5000):
        obs, _, term, _, info = env.step(rng.choice([-1.0, 1.0], size=4))
        assert np.isfinite(obs).all() and not info["diverged"]
        if term:
            env.reset()
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_same_seed_same_trajectory_different_seed_differs():
    a = np.array(rollout(make(), 7, 200))
    b = np.array(rollout(make(), 7, 200))
    c = np.array(rollout(make(), 8, 200))
    assert a.shape == b.shape and np.array_equal(a, b)
    assert not np.array_equal(a[: len(c)], c[: len(a)])


def test_reset_builds_new_terrain_without_new_model():
    env = make().unwrapped
    env.reset(seed=1)
    model, first = env.physics.model, env.physics.terrains[0]
    env.reset(seed=2)
    assert env.physics.model is model
    assert not np.array_equal(first.y, env.physics.terrains[0].y)


@pytest.mark.parametrize(
    "joint, obs_angle, obs_speed", [(0, 4, 5), (1, 6, 7), (2, 9, 10), (3, 11, 12)]
)
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_driving_a_joint_moves_its_own_angle(joint, obs_angle, obs_speed, sign):
    env = make()
    obs0, _ = env.reset(seed=0)
    action = np.zeros(4, dtype=np.float32)
    action[joint] = 0.6 * sign
    obs, *_ = env.step(action)
    obs, *_ = env.step(action)
    assert np.sign(obs[obs_angle] - obs0[obs_angle]) == sign
    assert np.sign(obs[obs_speed]) == sign


GROUND = 10 / 3  # the flat course's height


def flat_course() -> Terrain:
    x = np.arange(200) * TERRAIN_STEP
    return Terrain(x=x, y=np.full(200, GROUND), boxes=np.zeros((0, 4)))


def test_leg_contacts_read_ground_under_foot_and_not_when_raised():
    env = make(terrain_roughness=0.0)
    obs, _ = env.reset(seed=0)
    for _ in range(40):  # settle on both feet
        obs, *_ = env.step(ZERO)
    assert obs[8] == 1.0 and obs[13] == 1.0
    lift = np.array([0.0, 0.0, 1.0, -1.0], dtype=np.float32)  # swing leg 2 forward, fold its knee
    for _ in range(12):
        obs, *_ = env.step(lift)
    assert obs[8] == 1.0 and obs[13] == 0.0


def lidar_on(terrain: Terrain) -> tuple[np.ndarray, float, float]:
    """The lidar on ``terrain`` from the reset state, and the hull origin (x, y) it reads from."""
    env = make().unwrapped
    env.reset(seed=0)
    physics = env.physics
    physics.reset([0], [terrain], [0.0])
    x, y = physics.qpos[0, :2] + physics.hull_origin
    return physics.lidar()[0], float(x), float(y)


# Box2D's rays, from its source: ray i leaves the hull 1.5 i / 10 rad from straight down.
ANGLES = 1.5 * np.arange(10) / 10


def two_levels(rise: float, at: float) -> tuple[Terrain, float, float]:
    """The flat course raised by ``rise`` (lowered if negative) from the first vertex past
    ``at`` on; the x of the last vertex at the old level and of the first at the new one."""
    flat = flat_course()
    up = flat.x > at
    k = int(np.argmax(up))
    course = Terrain(flat.x, np.where(up, flat.y + rise, flat.y), flat.boxes)
    return course, flat.x[k - 1], flat.x[k]


def expected_on_two_levels(x, y, rise, last_old, first_new):
    """Per ray: the fraction worked out from the geometry, or the open interval it must lie in
    when it meets the one sloped segment between the levels; and which case each ray is."""
    h_old, h_new = y - GROUND, y - GROUND - rise  # hull height above each level
    # Where a ray meets an endless level h below the hull, and after what fraction of its length.
    reach_old, reach_new = x + h_old * np.tan(ANGLES), x + h_new * np.tan(ANGLES)
    t_old, t_new = h_old / np.cos(ANGLES) / LIDAR_RANGE, h_new / np.cos(ANGLES) / LIDAR_RANGE
    before = reach_old <= last_old  # meets the old level before the slope begins
    beyond = ~before & (reach_new >= first_new)  # passes over the slope, meets the new level
    exact = np.where(before, np.minimum(t_old, 1.0), np.minimum(t_new, 1.0))
    low, high = np.minimum(t_old, t_new), np.minimum(np.maximum(t_old, t_new), 1.0)
    return exact, low, high, before, beyond


def test_lidar_reads_the_geometry_on_flat_ground_a_step_up_a_drop_and_a_pit():
    flat, x, y = lidar_on(flat_course())
    # The hull stands 2.4 above the ground: each ray meets it h / cos(angle) away, a fraction
    # of the 160/30 range; the last two, at 1.2 and 1.35 rad, run out of range first.
    h = y - GROUND
    assert 2.0 < h < 3.0
    expected = h / np.cos(ANGLES) / LIDAR_RANGE
    assert (expected[:8] < 1.0).all() and (expected[8:] > 1.0).all()
    np.testing.assert_allclose(flat, np.minimum(expected, 1.0), rtol=1e-12, atol=1e-12)
    assert (flat[8:] == 1.0).all()

    for rise, at in ((1.0, INIT_X + 1.0), (-0.5, INIT_X + 1.0)):  # a step up, a drop
        course, last_old, first_new = two_levels(rise, at)
        read, x, y = lidar_on(course)
        exact, low, high, before, beyond = expected_on_two_levels(x, y, rise, last_old, first_new)
        slope = ~before & ~beyond
        assert before.any() and beyond.any() and slope.any(), (rise, before, beyond)
        np.testing.assert_allclose(read[before], exact[before], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(read[beyond], exact[beyond], rtol=1e-12, atol=1e-12)
        assert ((low[slope] < read[slope]) & (read[slope] < high[slope])).all(), (rise, read)
        # The rays that meet the ground past the old level read less up a step, more down a drop.
        changed = ~before & (read < 1.0)
        assert (np.sign(flat[changed] - read[changed]) == np.sign(rise)).all()

    # A pit 50 deep from under the hull on: no ray reaches its floor.
    deep, _, _ = two_levels(-50.0, INIT_X - 1.0)
    assert (lidar_on(deep)[0] == 1.0).all()


def test_signs_of_hull_angle_and_velocities():
    env = make(terrain_roughness=0.0).unwrapped
    env.reset(seed=0)
    physics = env.physics
    physics.qpos[0, 2] = 0.2  # pitch the nose up (counter-clockwise)
    physics.qvel[0, :3] = [1.0, 0.5, 0.3]
    obs = env.task._observe(np.array([0]))[0][0]
    assert obs[0] == pytest.approx(0.2)
    assert obs[1] > 0 and obs[2] > 0 and obs[3] > 0


def test_reward_terms_add_up_and_info_has_positions():
    env = make()
    env.reset(seed=3)
    rng = np.random.default_rng(3)
    for _ in range(200):
        _, reward, term, trunc, info = env.step(rng.uniform(-1, 1, 4))
        terms = [info[k] for k in ("reward_forward", "reward_angle", "reward_ctrl", "reward_fall")]
        assert sum(terms) == reward
        assert {"x_position", "x_velocity"} <= info.keys()
        if term or trunc:
            break


def test_a_fall_costs_100_and_ends_the_episode():
    env = make()
    env.reset(seed=0)
    for _ in range(1600):
        _, reward, term, _, info = env.step(np.ones(4))  # both legs kick forward: on its back
        if term:
            break
    assert term and info["fallen"] and reward == -100.0


def test_time_limit_truncates_at_1600():
    env = make()
    env.reset(seed=0)
    env.unwrapped.physics.batch.expand("opt.gravity")[:] = 0  # only the limit can end it
    steps, trunc = 0, False
    while not trunc and steps < 2000:
        _, _, term, trunc, _ = env.step(ZERO)
        steps += 1
        assert not term
    assert steps == 1600 and trunc


@pytest.mark.parametrize(
    "env_id",
    ["PlanarBiped-v1", "PlanarBipedHardcore-v1", "PlanarBiped-v2", "PlanarBipedHardcore-v2"],
)
def test_reaching_the_end_terminates(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    physics = env.unwrapped.physics
    physics.qpos[0, 0] = TERRAIN_END_X - INIT_X + 0.05
    _, _, term, _, info = env.step(ZERO)
    assert term and not info["fallen"]


@pytest.mark.parametrize(
    "bad, message",
    [
        (np.array([np.nan, 0, 0, 0]), "finite"),
        (np.array([np.inf, 0, 0, 0]), "finite"),
        (np.zeros(3), "shape"),
        (np.zeros((2, 4)), "shape"),
        ("walk", "numbers"),
    ],
)
def test_bad_actions_raise_and_leave_the_state_alone(bad, message):
    env = make().unwrapped
    env.reset(seed=0)
    clock = env.physics.batch.bind("time")
    before = (env.physics.qpos.copy(), env.physics.qvel.copy(), clock.copy())
    with pytest.raises(ValueError, match=message):
        env.step(bad)
    after = (env.physics.qpos, env.physics.qvel, clock)
    assert all(np.array_equal(b, a) for b, a in zip(before, after, strict=True))


def test_out_of_range_actions_are_clipped():
    a, b = make(), make()
    a.reset(seed=0)
    b.reset(seed=0)
    oa, ra, *_ = a.step(np.array([5.0, -3.0, 1.0, -1.0]))
    ob, rb, *_ = b.step(np.array([1.0, -1.0, 1.0, -1.0]))
    assert np.array_equal(oa, ob) and ra == rb


def test_make_vec_and_namespaced_id():
    envs = gym.make_vec("PlanarBiped-v1", num_envs=2)
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (2, 24)
    envs.close()
    code = (
        "import gymnasium as g; e = g.make('bipedal_mj:PlanarBiped-v1'); "
        "print(e.reset(seed=0)[0].shape)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "(24,)" in out.stdout


@pytest.mark.parametrize("hardcore", [False, True])
def test_v0_is_v1_with_five_substeps(hardcore):
    """The older id keeps the dynamics its results came from: v1's model, five substeps."""
    name = "PlanarBipedHardcore" if hardcore else "PlanarBiped"
    old = gym.make(f"{name}-v0")
    new, new_at_five = gym.make(f"{name}-v1"), gym.make(f"{name}-v1", frame_skip=5)
    assert old.unwrapped.physics.frame_skip == 5 and new.unwrapped.physics.frame_skip == 4
    assert old.unwrapped.physics.model.opt.timestep == pytest.approx(0.004)
    assert new.unwrapped.physics.model.opt.timestep == pytest.approx(0.005)
    a, b, c = (rollout(env, seed=3, steps=60) for env in (old, new_at_five, new))
    assert np.array_equal(a, b)
    assert len(a) == len(c) and not np.array_equal(a, c)
    # The vector envs get the id's substeps too.
    native = gym.make_vec(f"{name}-v0", num_envs=2)
    sync = gym.make_vec(f"{name}-v0", num_envs=2, vectorization_mode="sync")
    assert native.unwrapped.physics.frame_skip == 5
    assert [env.unwrapped.physics.frame_skip for env in sync.envs] == [5, 5]


@pytest.mark.parametrize("hardcore", [False, True])
def test_v2_is_v1_with_box2ds_landing(hardcore):
    name = "PlanarBipedHardcore" if hardcore else "PlanarBiped"
    v2, v1_landing = gym.make(f"{name}-v2"), gym.make(f"{name}-v1", toi_landing=True)
    assert v2.unwrapped.physics.options == v1_landing.unwrapped.physics.options
    assert v2.spec.max_episode_steps == gym.spec(f"{name}-v1").max_episode_steps
    assert np.array_equal(rollout(v2, seed=3, steps=60), rollout(v1_landing, seed=3, steps=60))


def test_the_default_ids_are_not_called_out_of_date_beside_v2():
    """Gymnasium tells users of an id with a higher version to move to it; v1 stays the
    default, so making v1 (or v0) says nothing of v2."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        import bipedal_mj.registration

        bipedal_mj.registration.register_envs()  # its filter goes in after simplefilter's
        for env_id in ("PlanarBiped-v1", "PlanarBipedHardcore-v1", "PlanarBiped-v0"):
            gym.make(env_id).close()
    assert not [w for w in caught if "out of date" in str(w.message)]


def test_the_agents_train_on_the_latest_id_by_default():
    from agents.config import Config
    from bipedal_mj.registration import DEFAULT_ID

    assert Config.env_id == DEFAULT_ID


def test_unknown_env_id_is_a_clear_error():
    with pytest.raises(gym.error.Error, match="PlanarBiped"):
        gym.make("PlanarBiped-v9")


def test_hardcore_course_has_obstacles_and_runs():
    env = gym.make("PlanarBipedHardcore-v1")
    env.reset(seed=0)
    assert len(env.unwrapped.physics.terrains[0].boxes) > 0
    for _ in range(100):
        obs, _, term, trunc, _ = env.step(env.action_space.sample())
        assert np.isfinite(obs).all()
        if term or trunc:
            env.reset()


@requires_box2d
@pytest.mark.parametrize(
    "hardcore, obstacle_rate", [(False, 1.0), (True, 1.0), (True, 1)]
)  # obstacle_rate 1 (the default) draws nothing of its own
def test_same_seed_same_course_as_box2d(hardcore, obstacle_rate):
    box2d = gym.make("BipedalWalker-v3", hardcore=hardcore).unwrapped
    for seed in range(5):
        box2d.reset(seed=seed)
        rng, _ = gym.utils.seeding.np_random(seed)
        ours = generate_terrain(rng, hardcore, obstacle_rate=obstacle_rate)
        assert np.array_equal(ours.y, box2d.terrain_y)
        assert len(ours.boxes) == len(box2d.terrain) - (len(ours.x) - 1)
        # Every draw the same, to the last: the next one, Box2D's push, comes out equal.
        rng.uniform(-INITIAL_RANDOM, INITIAL_RANDOM)
        assert rng.bit_generator.state == box2d.np_random.bit_generator.state


def test_obstacle_weights_make_a_kind_more_or_less_likely():
    from bipedal_mj.terrain import obstacles

    def kinds(weights, seeds=range(60)):
        draws = [np.random.default_rng(seed) for seed in seeds]
        courses = [generate_terrain(rng, True, 1.0, 1.0, weights) for rng in draws]
        drawn = [o.kind for course in courses for o in obstacles(course)]
        return {kind: drawn.count(kind) / len(drawn) for kind in set(drawn)}

    only = {"low stump": 0, "pit": 0, "stairs up": 0, "stairs down": 0}
    assert kinds(only) == {"high stump": 1.0}  # the rest weighed 0
    more = kinds({"high stump": 4})  # 4/6 of 6/9: 4/9 of the obstacles, from Box2D's 1/6
    assert 0.38 < more["high stump"] < 0.5 and 0.18 < more["pit"] < 0.27
    env = gym.make("PlanarBipedHardcore-v1", obstacle_weights=only)
    env.reset(seed=4)
    assert {o.kind for o in obstacles(env.unwrapped.terrain)} == {"high stump"}
    for _ in range(20):
        obs, *_ = env.step(env.action_space.sample())
    assert np.isfinite(obs).all()
    with pytest.raises(ValueError, match="hardcore courses' knob"):
        gym.make("PlanarBiped-v1", obstacle_weights={"pit": 2})


def test_obstacle_rate_thins_the_hardcore_courses_obstacles_and_one_is_box2ds():
    def course(seed: int, rate: float) -> Terrain:
        return generate_terrain(gym.utils.seeding.np_random(seed)[0], True, obstacle_rate=rate)

    boxes = {rate: [len(course(seed, rate).boxes) for seed in range(20)] for rate in (0, 0.3, 1)}
    assert boxes[0] == [0] * 20  # grass stretches only
    assert 0 < sum(boxes[0.3]) < 0.6 * sum(boxes[1])  # (1 is Box2D's: the test above)
    env = gym.make("PlanarBipedHardcore-v1", obstacle_rate=0.0)
    env.reset(seed=4)
    assert len(env.unwrapped.terrain.boxes) == 0
    for _ in range(20):
        obs, *_ = env.step(env.action_space.sample())
    assert np.isfinite(obs).all()
    envs = gym.make_vec("PlanarBipedHardcore-v1", 3, obstacle_rate=0.0)
    envs.reset(seed=4)
    assert all(len(course.boxes) == 0 for course in envs.unwrapped.physics.terrains)
    envs.close()


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"obstacle_rate": 0.5}, "give hardcore=True"),
    ],
)
def test_a_bad_obstacle_rate_is_refused_by_name(kwargs, words):
    with pytest.raises(ValueError, match=words):
        make(**kwargs)


@requires_box2d
def test_start_matches_box2d_after_its_settling_step():
    box2d = gym.make("BipedalWalker-v3")
    ours = make()
    for seed in range(5):
        box2d.reset(seed=seed)
        expected, *_ = box2d.step(ZERO)
        obs, _ = ours.reset(seed=seed)
        # Joint speeds come from a linear fit of Box2D's snap; the rest is close to exact.
        assert np.allclose(obs[[0, 2, 4, 6, 9, 11]], expected[[0, 2, 4, 6, 9, 11]], atol=0.01)
        assert np.allclose(obs[14:], expected[14:], atol=0.01)


def test_headless_render_is_not_blank_and_mp4_has_every_frame(tmp_path):
    import imageio.v2 as imageio

    from bipedal_mj.record import record_video

    env = make(render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(60):  # off the start, so the view has scrolled
        env.step(np.array([0.3, 0.0, -0.3, 0.0]))
    frame = env.render().astype(int)
    assert frame.shape == (400, 600, 3)
    sky, ground = frame[:40].reshape(-1, 3), frame[-40:].reshape(-1, 3)
    assert (sky[:, 2] > sky[:, 1] + 20).mean() > 0.95  # bluish sky above
    assert (ground[:, 1] > ground[:, 2] + 30).mean() > 0.95  # green ground below
    purple = (frame[..., 2] > frame[..., 1] + 60) & (frame[..., 0] > frame[..., 1] + 30)
    assert purple[:, 60:240].sum() > 300  # the hull, a fifth of the way in as Box2D draws it
    env.close()
    out = tmp_path / "walk.mp4"
    frames = record_video(out, seed=0, max_steps=30)
    assert frames == 31
    with imageio.get_reader(str(out)) as reader:
        assert sum(1 for _ in reader) == 31


def test_record_rejects_bad_paths(tmp_path):
    from bipedal_mj.record import record_video

    with pytest.raises(ValueError, match="mp4"):
        record_video(tmp_path / "walk.gif", max_steps=1)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        record_video(tmp_path / "missing" / "walk.mp4", max_steps=1)


def test_an_episode_does_not_depend_on_the_ones_before():
    used = make()
    rollout(used, 11, 300)
    rollout(used, 12, 300)
    again = np.array(rollout(used, 5, 300))
    fresh = np.array(rollout(make(), 5, 300))
    assert np.array_equal(again, fresh)


def test_a_blown_up_simulation_ends_the_episode_with_a_flag_not_nan(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo logs the warning to MUJOCO_LOG.TXT in the cwd
    env = make()
    env.reset(seed=0)
    env.unwrapped.physics.qvel[0] = 1e12  # far past MuJoCo's velocity sanity bound
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # MuJoCo's own warning about the bad state
        obs, reward, term, trunc, info = env.step(ZERO)
    assert term and info["diverged"] and np.isfinite(obs).all() and reward == 0.0


def lifted(env: gym.Env, height: float = 2.0):
    """The walker's physics after a reset, raised ``height`` into the air and at rest."""
    env.reset(seed=0)
    physics = env.unwrapped.physics
    physics.qpos[0, 1] += height
    physics.qvel[0] = 0.0
    physics.batch.forward()
    return physics


def test_motor_reaches_its_target_speed_in_one_step_when_its_torque_allows():
    physics = lifted(make())
    # Box2D's motor: a light leg in the air is at SPEED * sign(a) after one step of full torque,
    # neither short of it nor past it (a velocity servo clamped at its bound overshoots).
    physics.step(np.array([[0.0, 1.0, 0.0, -1.0]]))
    assert physics.readings().joint_speeds[0, 1] == pytest.approx(6.0, abs=0.05)
    assert physics.readings().joint_speeds[0, 3] == pytest.approx(-6.0, abs=0.05)


def landing_delays(height: float) -> list[int]:
    """Drop the walker from ``height``; per lower leg, how many steps after the step at whose
    end it first touches the ground its contact flag reads 1."""
    import mujoco

    env = make(terrain_roughness=0.0)
    physics = lifted(env, height=height)
    body = physics.model.geom_bodyid
    legs = [
        mujoco.mj_name2id(physics.model, mujoco.mjtObj.mjOBJ_BODY, f"lower_leg_{k}") for k in (1, 2)
    ]
    touched, flagged = [None, None], [None, None]
    for t in range(40):
        env.unwrapped.step(ZERO)
        data = physics.data(0)
        mujoco.mj_forward(physics.batch.get_model(0), data)
        for k in range(2):
            on = any(legs[k] in (body[c.geom1], body[c.geom2]) for c in data.contact[: data.ncon])
            if on and touched[k] is None:
                touched[k] = t
            if physics.leg_contacts[0, k] and flagged[k] is None:
                flagged[k] = t
    return [f - t for f, t in zip(flagged, touched, strict=True)]


def test_a_foot_that_lands_during_a_step_reads_contact_at_its_end():
    # Box2D's continuous collision begins a landing's contact within the step. Here a contact
    # found at the start of a later substep does so too; one that appears only in the step's
    # last substep reads 1 a step later.
    delays = [d for h in (0.1, 0.15, 0.18, 0.22, 0.3, 0.4) for d in landing_delays(h)]
    assert all(0 <= d <= 1 for d in delays), delays
    assert delays.count(0) >= len(delays) // 2, delays
