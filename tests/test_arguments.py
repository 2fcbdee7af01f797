"""Bad input to every public entry point: a ValueError (or one CLI line) naming what was wrong,
and nothing half-made. Also the terrain capture and replay that reset's options allow."""

import re

import gymnasium as gym
import numpy as np
import pytest

from agents.cli import main as agents_main
from bipedal_mj.model import model_path
from bipedal_mj.terrain import load_terrain

BAD_KEYWORDS = [
    ("terrain_roughness", float("nan"), "terrain_roughness must be a finite number"),
    ("terrain_roughness", -0.5, "terrain_roughness must be >= 0"),
    ("obstacle_rate", 1.5, "obstacle_rate must be <= 1"),
    ("obstacle_rate", -0.1, "obstacle_rate must be >= 0"),
    ("obstacle_rate", float("nan"), "obstacle_rate must be a finite number"),
    ("obstacle_weights", {"tall stump": 2}, "unknown kind 'tall stump'; the kinds are low stump"),
    ("obstacle_weights", {"pit": -1}, r"obstacle_weights\['pit'\] must be a number >= 0"),
    ("obstacle_weights", {"pit": float("inf")}, r"obstacle_weights\['pit'\] must be finite"),
    (
        "obstacle_weights",
        {"pit": 0, "low stump": 0, "high stump": 0, "stairs up": 0, "stairs down": 0},
        "at least one kind",
    ),
    ("obstacle_weights", [("pit", 2)], "obstacle_weights must be a dict"),
    ("hardcore", "no", "hardcore must be True or False"),
    ("fall_penalty", "a", "fall_penalty must be a finite number"),
    ("ctrl_cost_weight", float("nan"), "ctrl_cost_weight must be a finite number"),
    ("forward_reward_weight", float("inf"), "forward_reward_weight must be a finite number"),
    ("angle_penalty_weight", None, "angle_penalty_weight must be a finite number"),
    ("frame_skip", 0, "frame_skip must be an integer >= 1"),
    ("frame_skip", 2.5, "frame_skip must be an integer >= 1"),
    ("contact_flag", "sometimes", "contact_flag must be one of"),
    ("xml_file", "/no/such/planar_biped.xml", "xml_file must be the path of an existing file"),
    ("xml_file", 3, "xml_file must be the path of an existing file"),
]


@pytest.mark.parametrize("env_id", ["PlanarBiped-v1", "PlanarBipedHardcore-v1"])
@pytest.mark.parametrize(("name", "value", "message"), BAD_KEYWORDS)
def test_make_rejects_bad_keywords_by_name(env_id, name, value, message):
    with pytest.raises(ValueError, match=message):
        gym.make(env_id, **{name: value})
    with pytest.raises(ValueError, match=message):
        gym.make_vec(env_id, num_envs=2, **{name: value})


def test_both_envs_take_the_task_options_from_one_place():
    """The single and the vector env list TaskOptions' fields with its defaults, hand an
    unknown keyword back as Python does, and give the task and physics the checked object."""
    import dataclasses
    import inspect

    from bipedal_mj.env import PlanarBipedEnv
    from bipedal_mj.options import TASK_KEYWORDS, TaskOptions
    from bipedal_mj.vector import PlanarBipedVectorEnv

    defaults = dataclasses.asdict(TaskOptions())
    for cls in (PlanarBipedEnv, PlanarBipedVectorEnv):
        parameters = inspect.signature(cls).parameters
        assert {name: parameters[name].default for name in TASK_KEYWORDS} == defaults
        with pytest.raises(
            TypeError, match=rf"{cls.__name__}\.__init__\(\) got an unexpected keyword"
        ):
            cls(**({"num_envs": 1} if cls is PlanarBipedVectorEnv else {}), hard_core=True)
    for env in (gym.make("PlanarBipedHardcore-v0"), gym.make_vec("PlanarBipedHardcore-v0", 2)):
        options = env.unwrapped.options
        assert options == TaskOptions(hardcore=True, frame_skip=5)
        assert env.unwrapped.task.options is options and env.unwrapped.physics.options is options


def test_the_docstrings_table_of_arguments_gives_the_defaults_the_envs_take():
    """The env's docstring table (the one users read) against the signature (the one that
    runs): every keyword is in the table, with its default."""
    import inspect

    from bipedal_mj.env import PlanarBipedEnv

    doc = PlanarBipedEnv.__doc__
    table = {
        name: eval(default)  # literals, some written as arithmetic (130 / 30)
        for name, default in re.findall(r"^\s*\| ``(\w+)`` \| ``([^`]+)`` \|", doc, re.M)
    }
    pair = re.search(r"\| ``(\w+)``, ``(\w+)`` \| ``(\d+)``, ``(\d+)`` \|", doc)
    table.update({pair[1]: int(pair[3]), pair[2]: int(pair[4])})  # width, height on one row
    parameters = inspect.signature(PlanarBipedEnv).parameters
    assert set(parameters) == set(table)
    for name, parameter in parameters.items():
        default = parameter.default
        assert table[name] == (pytest.approx(default) if isinstance(default, float) else default)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"render_mode": "video"}, "render_mode must be one of"),
        ({"width": 0}, "width must be an integer >= 1"),
        ({"height": "tall"}, "height must be an integer >= 1"),
        ({"draw_lidar": "yes"}, "draw_lidar must be True or False"),
    ],
)
def test_single_env_rejects_bad_render_settings(kwargs, message):
    with pytest.raises(ValueError, match=message):
        gym.make("PlanarBiped-v1", **kwargs)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"num_envs": 0}, "num_envs must be an integer >= 1"),
        ({"num_envs": 2, "nthread": -1}, "nthread must be an integer >= 0"),
        ({"num_envs": 2, "max_episode_steps": 0}, "max_episode_steps must be an integer >= 1"),
    ],
)
def test_vector_env_rejects_bad_sizes(kwargs, message):
    with pytest.raises(ValueError, match=message):
        gym.make_vec("PlanarBiped-v1", **kwargs)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"push": float("nan")}, "'push' must be a finite number"),
        ({"push": 7.0}, r"'push' must be in \[-5, 5\]"),
        ({"psuh": 1.0}, r"unknown reset option\(s\) \['psuh'\]; the options are"),
        ({"terrain": 3}, "'terrain' must be a Terrain"),
        ({"terrain": {"x": [0.0], "y": [0.0], "boxes": np.zeros((0, 4))}}, "x must be the 200"),
        ("push", "reset options must be a dict"),
    ],
)
def test_reset_rejects_bad_options_and_keeps_the_episode(options, message):
    env = gym.make("PlanarBiped-v1")
    obs, _ = env.reset(seed=0)
    env.step(np.zeros(4))
    before = env.unwrapped.task.get_state()
    with pytest.raises(ValueError, match=message):
        env.reset(options=options)
    after = env.unwrapped.task.get_state()
    np.testing.assert_array_equal(after["obs"][0], before["obs"][0])
    env.step(np.zeros(4))  # the episode goes on


# A body with a joint of its own ahead of the walker's, which would shift the walker in qpos.
EXTRA_BODY = (
    '<body name="extra" pos="0 0 -20"><joint name="extra" type="slide" axis="1 0 0"/>'
    '<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body>'
)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda xml: xml[:200], "cannot load the walker's model"),
        (lambda xml: xml.replace('name="lower_leg_2"', 'name="shin_2"'), "'lower_leg_2'"),
        (lambda xml: xml.replace('class="terrain"', 'class="ground"'), 'class="terrain"'),
        (lambda xml: xml.replace('name="motor_knee_2"', 'name="knee_motor"'), "'motor_knee_2'"),
        (lambda xml: xml.replace('camera name="side"', 'camera name="front"'), "camera named"),
        (
            lambda xml: xml.replace('<body name="hull"', EXTRA_BODY + '<body name="hull"'),
            "must begin qpos and qvel with the joints root_x",
        ),  # fmt: skip
    ],
)
def test_an_xml_file_without_the_walkers_names_is_refused_with_what_is_missing(
    tmp_path, edit, message
):
    path = tmp_path / "walker.xml"
    path.write_text(edit(model_path().read_text()))
    with pytest.raises(ValueError, match=re.escape(message)):
        gym.make("PlanarBiped-v1", xml_file=path)
    with pytest.raises(ValueError, match=re.escape(message)):
        gym.make_vec("PlanarBiped-v1", num_envs=2, xml_file=str(path))


def test_xml_file_steps_the_given_model(tmp_path):
    """A copy of the model steps exactly as the default; a changed copy steps differently."""
    copy, changed = tmp_path / "copy.xml", tmp_path / "changed.xml"
    xml = model_path().read_text()
    copy.write_text(xml)
    changed.write_text(xml.replace('friction="0.707"', 'friction="0.2"'))

    def walk(**kwargs) -> np.ndarray:
        env = gym.make("PlanarBipedHardcore-v1", **kwargs)
        env.reset(seed=4)
        rng = np.random.default_rng(0)
        return np.array([env.step(rng.uniform(-1, 1, 4))[0] for _ in range(60)])

    def walk_vector(**kwargs) -> np.ndarray:
        envs = gym.make_vec("PlanarBiped-v1", num_envs=3, **kwargs)
        envs.reset(seed=4)
        rng = np.random.default_rng(0)
        return np.array([envs.step(rng.uniform(-1, 1, (3, 4)))[0] for _ in range(60)])

    for run in (walk, walk_vector):
        default = run()
        assert np.array_equal(run(xml_file=copy), default)
        assert not np.allclose(run(xml_file=changed), default)


def test_a_terrain_with_obstacles_needs_hardcore():
    hard = gym.make("PlanarBipedHardcore-v1")
    hard.reset(seed=0)
    course = hard.unwrapped.terrain
    assert len(course.boxes) > 0
    with pytest.raises(ValueError, match="obstacle boxes, but this env was made without hardcore"):
        gym.make("PlanarBiped-v1").reset(options={"terrain": course})


@pytest.mark.parametrize("env_id", ["PlanarBiped-v1", "PlanarBipedHardcore-v1", "PlanarBiped-v2"])
def test_terrain_saved_and_replayed_gives_the_same_course_and_episode(tmp_path, env_id):
    env = gym.make(env_id)
    actions = np.random.default_rng(0).uniform(-1, 1, (60, 4))

    def play(seed, options=None):
        obs, _ = env.reset(seed=seed, options=options)
        return np.array([obs] + [env.step(a)[0] for a in actions])

    original = play(7)
    course = env.unwrapped.terrain
    course.save(tmp_path / "course.npz")
    replayed = load_terrain(tmp_path / "course.npz")
    # The same course under the same seed is the same episode, to the last bit.
    np.testing.assert_array_equal(play(7, {"terrain": replayed}), original)
    # Under another seed the course is the saved one, and only the push is that seed's.
    play(123, {"terrain": course.as_dict(), "push": 1.5})
    assert np.array_equal(env.unwrapped.terrain.y, course.y)
    assert np.array_equal(env.unwrapped.terrain.boxes, course.boxes)
    env.reset(seed=123)
    assert not np.array_equal(env.unwrapped.terrain.y, course.y)


def test_vector_env_replays_each_copys_course():
    envs = gym.make_vec("PlanarBipedHardcore-v1", num_envs=3)
    envs.reset(seed=10)
    courses = envs.unwrapped.terrains
    envs.reset(seed=99, options={"terrain": [courses[2], None, courses[0]]})
    now = envs.unwrapped.terrains
    assert np.array_equal(now[0].y, courses[2].y) and np.array_equal(now[2].y, courses[0].y)
    assert not np.array_equal(now[1].y, courses[1].y)  # drawn from seed 100
    with pytest.raises(ValueError, match="must be a list of 3 courses"):
        envs.reset(options={"terrain": courses[:2]})


def test_load_terrain_rejects_a_file_that_is_not_a_course(tmp_path):
    (tmp_path / "bad.npz").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="cannot read a course"):
        load_terrain(tmp_path / "bad.npz")
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    with pytest.raises(ValueError, match="keys x, y, boxes"):
        load_terrain(tmp_path / "other.npz")
    with pytest.raises(ValueError, match="cannot read a course"):
        load_terrain(tmp_path / "missing.npz")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["evaluate", "ppo", "--env", "Pendulum-v1", "--episodes", "2"],
            "does not fit this policy",
        ),
        (
            ["evaluate", "ppo", "--env", "CartPole-v1", "--episodes", "2"],
            "does not fit this policy",
        ),
        (["record", "ppo", "--out", "walk.gif"], "must end in .mp4"),
    ],
)
def test_cli_answers_bad_input_with_one_line_and_exit_2(argv, message, capsys, tmp_path):
    if argv[0] == "record":
        argv = [*argv[:-1], str(tmp_path / argv[-1])]
    assert agents_main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_a_renamed_preset_is_refused_with_its_new_name():
    from agents.config import get_preset
    from agents.errors import UsageError

    with pytest.raises(UsageError, match="preset 'seed' is now called 'study'"):
        get_preset("seed")
    assert get_preset("study").gamma == 0.95  # the study's table


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["record", "--out", "walk.gif", "--max-steps", "1"], "must end in .mp4"),
        (["record", "--env", "NoSuch-v0", "--out", "walk.mp4"], "doesn't exist"),
    ],
)
def test_env_cli_answers_bad_input_with_one_line_and_exit_2(argv, message, capsys, tmp_path):
    from bipedal_mj.__main__ import main as env_main

    argv = [str(tmp_path / a) if a.startswith("walk.") else a for a in argv]
    assert env_main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_evaluate_splits_test_and_validation_episodes_apart(capsys):
    from agents.vecenv import episode_seed

    assert agents_main(["evaluate", "ppo", "--episodes", "1", "--split", "validation"]) == 0
    assert "seed 2000" in capsys.readouterr().out
    # The two splits' episodes are different courses: no episode seed in common.
    test = {episode_seed(1000, g) for g in range(1000)}
    validation = {episode_seed(2000, g) for g in range(1000)}
    assert not test & validation


def test_every_config_field_is_a_documented_train_flag():
    import argparse
    from dataclasses import fields

    from agents.config import Config
    from agents.config_flags import add_config_flags, config_changes, field_docs

    parser = argparse.ArgumentParser()
    add_config_flags(parser)
    docs = field_docs()
    for f in fields(Config):
        assert docs.get(f.name), f"{f.name} has no docstring"
        action = next(a for a in parser._actions if a.dest == f.name)
        assert action.help and "%%" not in action.help % {}, f.name  # help renders
    assert config_changes(parser.parse_args([])) == {}  # unset flags keep the preset's values
    args = parser.parse_args(
        ["--gamma", "0.99", "--no-anneal-lr", "--actor-hidden", "64", "32",
         "--max-grad-norm", "none", "--target-kl", "0.02", "--env", "X-v0", "--steps", "7"]
    )  # fmt: skip
    assert config_changes(args) == {
        "gamma": 0.99, "anneal_lr": False, "actor_hidden": (64, 32), "max_grad_norm": None,
        "target_kl": 0.02, "env_id": "X-v0", "total_steps": 7,
    }  # fmt: skip


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--actor-hidden", "-3"], "actor_hidden must be one or more positive widths"),
        (["--checkpoint-every", "nan"], "checkpoint_every must be a finite number"),
        (["--actor-lr", "-1"], "actor_lr must be > 0"),
        (["--icm-beta", "2"], "icm_beta must be <= 1"),
        (["--max-grad-norm", "0"], "max_grad_norm must be > 0"),
    ],
)
def test_train_flags_are_checked_before_anything_is_built(flags, message, capsys, tmp_path):
    out = tmp_path / "run"
    code = None
    try:
        code = agents_main(["train", *flags, "--steps", "10", "--out", str(out)])
    except SystemExit as exit_:  # argparse's own type errors
        code = exit_.code
    assert code == 2 and message in capsys.readouterr().err
    assert not out.exists()
