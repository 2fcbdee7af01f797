"""Domain randomization (bipedal_mj.domain): each knob changes what it names and nothing else,
draws replay from the seed, and with every knob off the env is today's."""

import copy
import json
import pickle

import gymnasium as gym
import mujoco
import numpy as np
import pytest

from bipedal_mj import landing
from bipedal_mj.domain import BODIES, JOINTS, KNOB_FIELDS, RANGE_KEYWORDS, STUDY_RANGES
from bipedal_mj.start_state import load_start_state
from bipedal_mj.terrain import generate_terrain
from tests.conftest import requires_box2d

ALL_ON = STUDY_RANGES
assert set(ALL_ON) == set(RANGE_KEYWORDS)


def model_fields(env) -> dict[str, np.ndarray]:
    """Every numeric field of walker 0's model as its simulation runs it."""
    model = env.unwrapped.physics.batch.get_model(0)
    out = {}
    for name in dir(model):
        value = getattr(model, name, None)
        if isinstance(value, np.ndarray) and value.dtype.kind in "fiu":
            out[name] = value.copy()
    return out


def changed(a: dict, b: dict) -> set[str]:
    return {k for k in a if not np.array_equal(a[k], b[k])} - {"cam_poscom0"}  # a camera's


def walker_ids(model, obj, names):
    return [mujoco.mj_name2id(model, obj, name) for name in names]


SCALE = 1.25
# knob -> the model fields it may change (besides the motors, which are the physics' own).
NAMED = {knob: set(fields) for knob, fields in KNOB_FIELDS.items()}


@pytest.mark.parametrize("knob", [k.removesuffix("_range") for k in RANGE_KEYWORDS])
def test_each_knob_changes_what_it_names_and_nothing_else(knob):
    value = {"push": (12.0, 12.0), "terrain_roughness": (2.0, 2.0)}.get(knob, (SCALE, SCALE))
    env, plain = gym.make("PlanarBiped-v1", **{f"{knob}_range": value}), gym.make("PlanarBiped-v1")
    _, info = env.reset(seed=3)
    assert np.all(info[knob] == value[0])
    terrain = env.unwrapped.terrain
    if knob == "terrain_roughness":  # the seed's own course, at the drawn roughness
        rng = gym.utils.seeding.np_random(3)[0]
        assert np.array_equal(terrain.y, generate_terrain(rng, roughness=2.0).y)
    else:  # the knobs leave the seed's course as the plain env draws it
        plain.reset(seed=3)
        assert np.array_equal(terrain.y, plain.unwrapped.terrain.y)
    # Everything else against the plain env on the same course (and push, but for its knob).
    fixed = {"terrain": terrain} | ({} if knob == "push" else {"push": 0.0})
    env.reset(seed=3, options=fixed)
    plain.reset(seed=3, options={"terrain": terrain, "push": 0.0})
    ours, theirs = model_fields(env), model_fields(plain)
    assert changed(ours, theirs) == NAMED.get(knob, set())
    p, q = env.unwrapped.physics, plain.unwrapped.physics
    model = q.model
    if knob == "body_mass_scale":
        bodies = walker_ids(model, mujoco.mjtObj.mjOBJ_BODY, BODIES)
        assert np.allclose(ours["body_mass"][bodies], SCALE * model.body_mass[bodies])
        assert np.allclose(ours["body_inertia"][bodies], SCALE * model.body_inertia[bodies])
        others = np.delete(np.arange(model.nbody), bodies)
        assert np.array_equal(ours["body_mass"][others], model.body_mass[others])
    elif knob == "friction_scale":
        assert np.allclose(ours["geom_friction"][:, 0], SCALE * model.geom_friction[:, 0])
        assert np.array_equal(ours["geom_friction"][:, 1:], model.geom_friction[:, 1:])
    elif knob == "joint_damping_scale":
        dofs = model.jnt_dofadr[walker_ids(model, mujoco.mjtObj.mjOBJ_JOINT, JOINTS)]
        assert np.allclose(ours["dof_damping"][dofs], SCALE * model.dof_damping[dofs])
        others = np.delete(np.arange(model.nv), dofs)
        assert np.array_equal(ours["dof_damping"][others], model.dof_damping[others])
    elif knob == "contact_softness":
        assert np.allclose(ours["geom_solref"][:, 0], SCALE * model.geom_solref[:, 0])
        assert np.array_equal(ours["geom_solref"][:, 1], model.geom_solref[:, 1])
    motors = (p._motor_speeds, p._motor_torques), (q._motor_speeds, q._motor_torques)
    for name, a, b in zip(("motor_speed_scale", "motor_torque_scale"), *motors, strict=True):
        assert np.allclose(a, SCALE * b) if knob == name else np.array_equal(a, b)
    if knob == "push":  # beyond Box2D's pushes: the table's trend on from its end at 5
        start = load_start_state()
        assert np.allclose(p.qvel[0], start.at(12.0)[1])
        assert not np.allclose(start.at(12.0)[1], start.at(5.0)[1])
    # And it moves the walker (on the same course the roughness moves nothing).
    actions = np.random.default_rng(0).uniform(-1, 1, (30, 4))
    obs_a = [env.step(a)[0] for a in actions]
    obs_b = [plain.step(a)[0] for a in actions]
    assert np.allclose(obs_a, obs_b) == (knob == "terrain_roughness")


def test_a_scale_of_one_steps_bit_for_bit_as_the_plain_env():
    ones = {
        k: (1.0, 1.0) for k in RANGE_KEYWORDS if k not in ("push_range", "terrain_roughness_range")
    }
    env, plain = gym.make("PlanarBiped-v1", **ones), gym.make("PlanarBiped-v1")
    env.reset(seed=4)
    options = {"terrain": env.unwrapped.terrain, "push": 1.5}
    obs_a, _ = env.reset(seed=4, options=options)
    obs_b, _ = plain.reset(seed=4, options=options)
    assert np.array_equal(obs_a, obs_b)
    assert changed(model_fields(env), model_fields(plain)) == set()
    for a in np.random.default_rng(1).uniform(-1, 1, (60, 4)):
        assert np.array_equal(env.step(a)[0], plain.step(a)[0])


def test_every_knob_off_is_todays_env():
    env = gym.make("PlanarBiped-v1", **{k: None for k in RANGE_KEYWORDS})
    _, info = env.reset(seed=0)
    assert env.unwrapped.physics._domain is None
    assert set(info) == {"x_position", "x_velocity", "fallen", "diverged"}
    plain = gym.make("PlanarBiped-v1")
    assert np.array_equal(plain.reset(seed=0)[0], env.reset(seed=0)[0])


@pytest.mark.parametrize("env_id", ["PlanarBiped-v1", "PlanarBiped-v2"])
def test_the_same_seed_draws_the_same_values_and_episode(env_id):
    runs = []
    for _ in range(2):
        env = gym.make(env_id, **ALL_ON)
        obs, info = env.reset(seed=21)
        rng = np.random.default_rng(2)
        steps = [env.step(rng.uniform(-1, 1, 4))[:2] for _ in range(80)]
        _, second = env.reset()  # the next episode draws on from the same generator
        runs.append((obs, info, steps, second))
    (obs, info, steps, second), (obs2, info2, steps2, second2) = runs
    assert np.array_equal(obs, obs2) and np.array_equal(
        info["body_mass_scale"], info2["body_mass_scale"]
    )
    assert all(
        np.array_equal(a[0], b[0]) and a[1] == b[1] for a, b in zip(steps, steps2, strict=True)
    )
    assert second["friction_scale"] == second2["friction_scale"] != info["friction_scale"]
    for keyword, (low, high) in ALL_ON.items():
        value = np.asarray(info[keyword.removesuffix("_range")])
        assert ((low <= value) & (value <= high)).all()


def test_landing_rows_follow_the_drawn_lower_legs_and_friction():
    env = gym.make(
        "PlanarBiped-v2", body_mass_scale_range=(1.5, 1.5), friction_scale_range=(0.5, 0.5)
    )
    env.reset(seed=0)
    physics = env.unwrapped.physics
    row, nominal = physics._userdata[0], physics._userdata_row
    assert row[landing.MU] == 0.5 * nominal[landing.MU]
    for k in range(2):
        mass = landing.HEADER + k * landing.LEG_BLOCK + landing.MASS
        assert row[mass] == pytest.approx(1.5 * nominal[mass])


@pytest.mark.parametrize("env_id", ["PlanarBiped-v1", "PlanarBiped-v2"])
def test_snapshots_and_copies_of_a_randomized_env_go_on_exactly(env_id):
    envs = gym.make_vec(env_id, num_envs=3, max_episode_steps=40, **ALL_ON).unwrapped
    envs.reset(seed=8)
    rng = np.random.default_rng(3)
    for _ in range(50):  # through resets, which draw new values
        envs.step(rng.uniform(-1, 1, (3, 4)))
    snapshot = copy.deepcopy(envs.get_state())
    clone = pickle.loads(pickle.dumps(envs))
    actions = rng.uniform(-1, 1, (60, 3, 4))
    first = [envs.step(a)[0] for a in actions]
    other = gym.make_vec(env_id, num_envs=3, max_episode_steps=40, **ALL_ON).unwrapped
    other.reset(seed=99)  # other draws, overwritten by the snapshot
    other.set_state(snapshot)
    for copy_ in (other, clone):
        assert all(np.array_equal(a, copy_.step(x)[0]) for a, x in zip(first, actions, strict=True))


BAD = [
    ("body_mass_scale_range", (0.0, 1.0)),
    ("friction_scale_range", (1.2, 0.8)),
    ("motor_torque_scale_range", (float("nan"), 1.0)),
    ("motor_speed_scale_range", "fast"),
    ("joint_damping_scale_range", (-1.0, 1.0)),
    ("contact_softness_range", (1.0, 2.0, 3.0)),
    ("push_range", (-100.0, 0.0)),
    ("terrain_roughness_range", (True, 2.0)),
    ("contact_softness_range", (0.3, 1.0)),  # below two timesteps: MuJoCo would clamp it
]


@pytest.mark.parametrize(("keyword", "value"), BAD)
def test_a_bad_range_is_a_value_error_naming_the_knob(keyword, value):
    with pytest.raises(ValueError, match=keyword):
        gym.make("PlanarBiped-v1", **{keyword: value})
    with pytest.raises(ValueError, match=keyword):
        gym.make_vec("PlanarBiped-v1", num_envs=2, **{keyword: value})


def test_roughness_and_its_range_are_not_given_together():
    with pytest.raises(ValueError, match="terrain_roughness_range"):
        gym.make("PlanarBiped-v1", terrain_roughness=0.5, terrain_roughness_range=(0.0, 1.0))


def test_the_push_table_goes_on_continuously_past_box2ds_range():
    start = load_start_state()
    inside, outside = start.at(5.0), start.at(5.0 + 1e-9)
    assert all(np.allclose(a, b, atol=1e-8) for a, b in zip(inside, outside, strict=True))
    assert np.array_equal(start.at(4.99)[0], start.at(4.99)[0])


def test_body_masses_take_a_range_per_body():
    ranges = ((1.4, 1.4), (1.0, 1.0), (1.0, 1.0), (1.0, 1.0), (1.0, 1.0))  # the hull alone
    env = gym.make("PlanarBiped-v1", body_mass_scale_range=ranges)
    _, info = env.reset(seed=0)
    assert np.array_equal(info["body_mass_scale"], [1.4, 1, 1, 1, 1])
    with pytest.raises(ValueError, match="body_mass_scale_range must be .* 5 such pairs"):
        gym.make("PlanarBiped-v1", body_mass_scale_range=((1.0, 1.2),) * 4)


@requires_box2d
def test_the_randomization_study_tables_its_walkers_and_resumes(tmp_path, monkeypatch, capsys):
    import sys

    from comparison.studies import randomization

    argv = ["randomization", "--plain", "ppo", "--randomized", "ppo-icm", "--episodes", "2"]
    monkeypatch.setattr(sys, "argv", [*argv, "--out", str(tmp_path)])
    randomization.main()
    out = capsys.readouterr().out
    assert "| ppo | plain |" in out and "| ppo-icm | randomized |" in out
    assert "randomized walkers keep >= 97% on Box2D" in out and "- weaker motors:" in out
    files = sorted(tmp_path.glob("*.eval.json"))
    assert len(files) == 2 * len(randomization.ENVS)
    slippery = json.loads((tmp_path / "ppo-on-slippery-ground.eval.json").read_text())
    assert slippery["env_kwargs"] == {"friction_scale_range": [0.5, 0.5]}
    stamps = [f.stat().st_mtime_ns for f in files]
    randomization.main()  # a second run reads them back
    assert [f.stat().st_mtime_ns for f in files] == stamps
    assert capsys.readouterr().out == out
    # The validation episodes are other episodes: played again, not read back.
    monkeypatch.setattr(sys, "argv", [*argv, "--out", str(tmp_path), "--split", "validation"])
    randomization.main()
    assert "2 validation episodes (seed 2000)" in capsys.readouterr().out
    slippery = json.loads((tmp_path / "ppo-on-slippery-ground.eval.json").read_text())
    assert slippery["seed"] == 2000


def test_a_knob_leaves_the_seeds_course_and_push_as_they_are():
    plain = gym.make("PlanarBiped-v1")
    env = gym.make(
        "PlanarBiped-v1", friction_scale_range=(0.5, 0.5), motor_speed_scale_range=(1.0, 1.2)
    )
    for seed in (0, 1000):
        assert np.array_equal(env.reset(seed=seed)[0], plain.reset(seed=seed)[0])
        assert np.array_equal(env.unwrapped.terrain.y, plain.unwrapped.terrain.y)
    first, _ = env.reset()
    again, _ = plain.reset()  # and so does the next episode of the same generator
    assert np.array_equal(first, again)


def test_restored_snapshots_leave_no_foreign_motors_or_landing_rows():
    def vec(env_id, **kwargs):
        envs = gym.make_vec(env_id, num_envs=1, **kwargs).unwrapped
        envs.reset(seed=0)
        return envs

    randomized, plain = (
        vec("PlanarBiped-v1", motor_torque_scale_range=(0.5, 0.5)),
        vec("PlanarBiped-v1"),
    )
    plain.set_state(randomized.get_state())  # the same layout: it continues that episode
    assert np.all(plain.physics._motor_torques == 40.0)
    plain.reset(seed=1)  # its own next episode has Box2D's motors
    assert np.all(plain.physics._motor_torques == 80.0)
    v2_plain, v2_pushed = vec("PlanarBiped-v2"), vec("PlanarBiped-v2", push_range=(-8.0, 8.0))
    v2_pushed.set_state(v2_plain.get_state())  # a snapshot without landing rows
    v2_pushed.reset(seed=2)
    assert np.isfinite(v2_pushed.physics._userdata).all()


def test_the_study_knows_a_runs_walker_file_by_its_runs_folder():
    from comparison.studies.randomization import walker_name

    assert walker_name("docs/runs/narrow-seed80/walker.pt") == "narrow-seed80"
    assert walker_name("runs/wide-seed81/best.pt") == "wide-seed81"
    assert walker_name("runs/plain-seed80") == "plain-seed80"
    assert walker_name("ppo-icm") == "ppo-icm" and walker_name("a/ppo.pt") == "ppo"
