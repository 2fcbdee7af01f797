"""The comparison report's fast parts: heuristic walker, observation ranges, the report itself."""

import json
import re
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from tests.conftest import requires_box2d

ROOT = Path(__file__).resolve().parents[1]

pytestmark = requires_box2d

HEURISTIC_SEED = 15  # a seed on which the heuristic walks past 500 steps on PlanarBiped-v1


SEEDS = [0, 1, 2, 3, 4]


class ActionLog(gym.Wrapper):
    """Each episode's actions and rewards as the env received and gave them."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.episodes: list[tuple[list[np.ndarray], list[float]]] = []

    def reset(self, **kwargs):
        self.episodes.append(([], []))
        return self.env.reset(**kwargs)

    def step(self, action):
        out = self.env.step(action)
        self.episodes[-1][0].append(np.array(action, copy=True))
        self.episodes[-1][1].append(float(out[1]))
        return out


@pytest.fixture(scope="module")
def logged():
    """The report's controllers over SEEDS, and what each env was fed (its ActionLogs, per env
    id, in the order made: one env per id plays every controller's episodes)."""
    from comparison import controllers

    logs: dict[str, list[ActionLog]] = {}
    make = gym.make

    def logged_make(env_id, **kwargs):
        env = ActionLog(make(env_id, **kwargs))
        logs.setdefault(env_id, []).append(env)
        return env

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(controllers.gym, "make", logged_make)
        # Five seeds: with three, whether one index's ranges agree hangs on which one or two of
        # the chaotic heuristic episodes walk (the report's 20 seeds agree on every index).
        results = controllers.run_controllers(SEEDS, log=lambda _: None)
    return results, logs


@pytest.fixture(scope="module")
def results(logged):
    return logged[0]


def test_heuristic_walks_forward_without_falling_on_a_fixed_seed():
    import gymnasium as gym

    from comparison.controllers import run_episode

    env = gym.make("PlanarBiped-v1")
    episode = run_episode(env, "heuristic", seed=HEURISTIC_SEED, max_steps=500)
    assert not episode.fallen
    assert episode.distance > 10.0  # over 1 m/s (Box2D's walker averages about 2.6 m/s)


def test_phase_lengths_count_whole_phases_after_the_start():
    from comparison.controllers import Episode, phase_lengths

    stay, put, push = "stay_on_one_leg", "put_other_down", "push_off"
    phases = (stay,) * 12 + (put,) * 3 + (push,) * 2 + (stay,) * 5 + (put,) * 4
    ep = Episode(0.0, len(phases), False, 0.0, np.zeros((1, 24)), phases)
    # After step 10: the stay phase running at step 10 and the last put phase are partial.
    assert phase_lengths([ep], skip=10) == {put: 3.0, push: 2.0, stay: 5.0}


def test_observation_index_ranges_agree(results):
    from bipedal_mj.observation import OBS_NAMES
    from comparison.spaces import index_agrees, observation_stats

    box2d = observation_stats(results, "BipedalWalker-v3")
    mujoco = observation_stats(results, "PlanarBiped-v1")
    disagree = [
        n for n, b, m in zip(OBS_NAMES, box2d, mujoco, strict=True) if not index_agrees(b, m)
    ]
    assert disagree == []


def test_observations_are_equal_in_the_same_state():
    from comparison.spaces import same_state_gaps

    assert same_state_gaps([0, 1, 2]).max() < 1e-4


def test_same_random_actions_and_fall_flags_on_both(logged):
    from comparison.controllers import CONTROLLERS

    results, logs = logged
    zero_b = results.get("zero", "BipedalWalker-v3")
    zero_m = results.get("zero", "PlanarBiped-v1")
    # Standing still with motors free: the same episode ends (the walker collapses) on both.
    assert [e.fallen for e in zero_b] == [e.fallen for e in zero_m]
    # What each env was fed, episode by episode: the controllers in order, SEEDS each.
    fed = {}
    for env_id in ("BipedalWalker-v3", "PlanarBiped-v1"):
        (log,) = logs[env_id]
        assert len(log.episodes) == len(CONTROLLERS) * len(SEEDS)
        k = CONTROLLERS.index("random") * len(SEEDS)
        fed[env_id] = log.episodes[k : k + len(SEEDS)]
        for episode, (actions, rewards) in zip(
            results.get("random", env_id), fed[env_id], strict=True
        ):
            # The report's episode is the one the env played: its length, its reward sum.
            assert episode.length == len(actions)
            assert episode.ret == pytest.approx(sum(rewards), rel=1e-12, abs=1e-9)
    for seed, (b, _), (m, _) in zip(
        SEEDS, fed["BipedalWalker-v3"], fed["PlanarBiped-v1"], strict=True
    ):
        # Gymnasium's protocol's zero action, then uniform draws from the episode's seed.
        draw = np.random.default_rng(seed)
        expected = [np.zeros(4)] + [draw.uniform(-1, 1, 4) for _ in range(max(len(b), len(m)))]
        for actions in (b, m):
            assert len(actions) > 20  # a random walker falls, but not at once
            np.testing.assert_array_equal(
                np.array(actions), np.array(expected[: len(actions)], dtype=np.float32)
            )
        n = min(len(b), len(m))
        assert np.array_equal(np.array(b[:n]), np.array(m[:n]))  # the same, step for step
    first = [np.array(b[1]) for b, _ in fed["BipedalWalker-v3"]]
    assert len({a.tobytes() for a in first}) == len(SEEDS)  # each seed its own actions


def test_report_is_written_and_names_every_section(tmp_path):
    from comparison.report import SECTIONS, CompareOptions, build_report, format_summary

    opts = CompareOptions(
        out=tmp_path,
        episodes=2,
        dynamics_seeds=1,
        dynamics_steps=30,
        learning_steps=1024,
        learning_seeds=1,
        eval_episodes=1,
        speed_steps=200,
        heuristic_seeds=3,
        hardcore_seeds=2,
    )
    path, summary = build_report(opts, log=lambda _: None)
    text = path.read_text()
    for title in SECTIONS:
        assert f"## {title}" in text
    assert "n/a" not in text.split("## 1.")[0]  # the summary has every number
    # Every placeholder was filled (a string that lost its f prefix prints its braces).
    assert not re.search(r"\{[a-z_]+\[", text), re.search(r".{40}\{[a-z_]+\[.{40}", text)
    fit = json.loads((ROOT / "comparison" / "fit_model.json").read_text())
    before, after = fit["cost_before"]["fit"], fit["cost_after"]["fit"]
    assert f"on the fit sequences {before:.2f} -> {after:.2f}" in text
    for name in ("dynamics_hull_angle.png", "dynamics_knee_angles.png", "learning_curves.png"):
        assert (tmp_path / name).stat().st_size > 1000
        assert f"]({name})" in text
    assert "heuristic return" in format_summary(summary)
    # The larger heuristic check runs on the test seeds, from 1000 (comparison.common).
    assert "heuristic over seeds 1000-1002" in format_summary(summary)
    assert "The same check over seeds 1000-1002" in text
    assert "hardcore: largest fixture vertex gap" in format_summary(summary)
    assert "lidar against Box2D's RayCast, hardcore courses" in format_summary(summary)
    assert "PlanarBiped-v2: heuristic against Box2D, seeds 1000-1002" in format_summary(summary)
    assert "| PlanarBiped-v2 |" in text.split("## 8.")[1]  # its one-step landing row


def test_hardcore_fixtures_are_ours_vertex_for_vertex():
    from comparison.hardcore import geometry_gaps

    gaps = geometry_gaps(list(range(6)))
    assert gaps.edges == 6 * 199 and gaps.polygons > 20
    # Box2D holds its vertices in float32: a few millionths on a 90-unit course.
    assert max(gaps.ground, gaps.boxes, gaps.tiles) < 2e-5, gaps


def test_hardcore_time_limit_and_course_end_are_box2ds():
    from gymnasium.envs.box2d import bipedal_walker as box2d

    from comparison.hardcore import episode_end

    end = episode_end()
    assert end["mujoco_limit"] == end["box2d_limit"] == 2000
    box2d_end = (box2d.TERRAIN_LENGTH - box2d.TERRAIN_GRASS) * box2d.TERRAIN_STEP
    assert end["course_end"] == pytest.approx(box2d_end)


@pytest.mark.parametrize("version", ["v1", "v2"])
def test_obstacle_contacts_are_found_and_predicted_one_step_at_a_time(version):
    from bipedal_mj.registration import V2_KWARGS
    from comparison.hardcore import obstacle_one_step_errors

    errors = obstacle_one_step_errors([0, 1, 2], **(V2_KWARGS if version == "v2" else {}))
    names = errors.pop("names")
    legs = errors["lower leg on an obstacle"]
    assert legs["steps"] > 50  # Box2D's heuristic walker meets stumps, stairs and pits
    # From Box2D's state, one step on predicts the next state better than "no change" does.
    for q in ("x", "y", "angle", "vx", "vy"):
        k = names.index(q)
        assert legs["error"][k] < 0.7 * legs["change"][k], q


def test_cli_rejects_bad_arguments(capsys):
    from comparison.__main__ import main

    with pytest.raises(SystemExit):
        main(["--episodes", "0"])
    assert "--episodes" in capsys.readouterr().err


def test_the_env_packages_old_compare_command_names_the_new_one(capsys):
    from bipedal_mj.__main__ import main

    assert main(["compare", "--episodes", "20"]) == 2
    err = capsys.readouterr().err
    assert "python -m comparison" in err and len(err.strip().splitlines()) == 1


def test_aligned_trajectories_start_in_the_same_state():
    import gymnasium as gym

    from comparison.sequences import hold
    from comparison.trajectories import SIGNALS, record

    b, m = (record(gym.make(e), 3, hold(5)) for e in ("BipedalWalker-v3", "PlanarBiped-v1"))
    for name in SIGNALS:
        assert abs(b[name][0] - m[name][0]) < 1e-4, name
    assert abs(b["hull_height"][5] - m["hull_height"][5]) < 0.02  # a passive settle tracks


def test_box2d_state_put_into_planar_biped_reads_back_the_same():
    import gymnasium as gym

    from comparison.trajectories import (
        aligned_start,
        box2d_readings,
        box2d_state,
        mujoco_readings,
    )

    box2d, ours = gym.make("BipedalWalker-v3"), gym.make("PlanarBiped-v1")
    aligned_start(box2d, 5)
    for _ in range(20):  # a moving state, not the settled start
        box2d.step(np.array([0.5, -0.5, -0.3, 0.8], dtype=np.float32))
    ours.reset(seed=5)
    physics = ours.unwrapped.physics
    physics.qpos[0], physics.qvel[0] = box2d_state(box2d)
    np.testing.assert_allclose(mujoco_readings(physics), box2d_readings(box2d), atol=1e-5)


def test_transition_residual_prefers_the_model_to_a_wrong_one():
    from comparison.model_fit import (
        TransitionResidual,
        read_model_values,
        record_box2d_runs,
    )

    residual = TransitionResidual(record_box2d_runs(("heuristic",), range(1), 80))
    now = read_model_values(residual.model)
    wrong = {**now, "margin": 0.005, "motor_impedance": 0.9}
    assert residual.cost(now) < residual.cost(wrong)
    assert residual.evaluations == 2


def test_model_fit_knobs_land_on_the_named_parts_of_the_v2_candidate():
    """The candidate's open knees and probes renumber joints and geoms: the knobs must be
    written at its own ids, leaving the probes (margin -1) and the knee slides alone."""
    import mujoco

    import bipedal_mj  # noqa: F401
    from bipedal_mj.registration import DEFAULT_ID, V2_KWARGS
    from comparison.model_fit import apply_to_env, read_model_values

    env = gym.make(DEFAULT_ID, **V2_KWARGS)
    model = env.unwrapped.physics.model
    values = {**read_model_values(model), "margin": 0.02, "damping": 0.3}
    apply_to_env(env, values)

    def find(obj: mujoco.mjtObj, name: str) -> int:
        return mujoco.mj_name2id(model, obj, name)

    batch_margin = env.unwrapped.physics.batch.expand("geom_margin")[0]
    for leg in ("lower_leg_1", "lower_leg_2"):
        assert batch_margin[find(mujoco.mjtObj.mjOBJ_GEOM, leg)] == 0.02
        assert batch_margin[find(mujoco.mjtObj.mjOBJ_GEOM, f"{leg}_probe")] == -1.0
    for knee in ("knee_1", "knee_2"):
        assert model.dof_damping[model.jnt_dofadr[find(mujoco.mjtObj.mjOBJ_JOINT, knee)]] == 0.3
        for axis in "xz":
            slide = model.jnt_dofadr[find(mujoco.mjtObj.mjOBJ_JOINT, f"{knee}_{axis}")]
            assert model.dof_damping[slide] == 0.0
    env.close()


def test_welch_t_and_two_proportion_z_by_hand():
    from comparison.stats import two_proportion_z, welch_t

    a, b = np.array([1.0, 2.0, 3.0, 4.0]), np.array([3.0, 5.0, 7.0])
    # mean 2.5 and 5; sample variances 5/3 and 4: se = sqrt(5/12 + 4/3)
    assert welch_t(a, b) == pytest.approx(2.5 / np.sqrt(5 / 12 + 4 / 3))
    assert welch_t(b, a) == pytest.approx(-welch_t(a, b))
    # 30/100 against 45/100: pooled p 0.375, se sqrt(0.375 * 0.625 * 0.02)
    assert two_proportion_z(30, 100, 45, 100) == pytest.approx(0.15 / np.sqrt(0.375 * 0.625 * 0.02))
    assert two_proportion_z(0, 10, 0, 20) == 0.0 and welch_t(np.ones(3), np.ones(4)) == 0.0


def _heuristic_by_hand(env_id: str, seed: int) -> tuple[float, int, bool, float]:
    """Gymnasium's heuristic walker from reset(seed) (first action zeros) in a new env, played
    here: return, length, fell, distance (hull x, end minus start)."""
    from bipedal_mj.heuristic import HeuristicWalker

    env = gym.make(env_id)
    obs, _ = env.reset(seed=seed)
    box2d = env_id == "BipedalWalker-v3"
    x0 = env.unwrapped.hull.position[0] if box2d else env.unwrapped.physics.readings().x[0]
    walker, action, total, steps = HeuristicWalker(), np.zeros(4, np.float32), 0.0, 0
    while True:
        obs, reward, term, trunc, info = env.step(action)
        total, steps = total + float(reward), steps + 1
        if term or trunc:
            break
        action = walker(obs)
    if box2d:
        x = env.unwrapped.hull.position[0]
        fell = bool(term and (env.unwrapped.game_over or x < 0))
    else:
        x, fell = info["x_position"], bool(info["fallen"])
    return total, steps, fell, float(x - x0)


def test_heuristic_comparison_states_each_statistic():
    import statistics

    from comparison.controllers import box2d_in_fresh_envs, run_controllers
    from comparison.stats import compare_episodes, table

    seeds = [0, 1, 2]
    ours = run_controllers(seeds, ("heuristic",), ("PlanarBiped-v1",), log=lambda _: None)
    box2d, mujoco = box2d_in_fresh_envs(seeds), ours.get("heuristic", "PlanarBiped-v1")
    # The episodes are those the walker plays: seed 1 again here, on each engine.
    for env_id, episodes in (("BipedalWalker-v3", box2d), ("PlanarBiped-v1", mujoco)):
        e = episodes[1]
        ret, length, fell, distance = _heuristic_by_hand(env_id, seeds[1])
        assert (e.ret, e.length, e.fallen) == (pytest.approx(ret, rel=1e-12), length, fell)
        assert e.distance == pytest.approx(distance, rel=1e-6, abs=1e-6)
    compared = compare_episodes(box2d, mujoco)
    assert [c.what for c in compared] == ["return", "fall rate", "distance", "speed (m/s)"]
    assert [c.statistic for c in compared] == ["Welch t", "two-proportion z", "Welch t", "Welch t"]

    def welch(a: list[float], b: list[float]) -> float:  # mean(b) - mean(a), sample variances
        se = (statistics.variance(a) / len(a) + statistics.variance(b) / len(b)) ** 0.5
        return (statistics.fmean(b) - statistics.fmean(a)) / se

    samples = {
        "return": lambda e: e.ret,
        "distance": lambda e: e.distance,
        "speed (m/s)": lambda e: e.distance / (e.length / 50),  # 50 control steps a second
    }
    for c in compared:
        if c.what == "fall rate":
            k_a, k_b = sum(e.fallen for e in box2d), sum(e.fallen for e in mujoco)
            assert (k_a, k_b) == (2, 1)  # on these seeds: a z that is not 0
            p = (k_a + k_b) / 6
            expected = (k_b / 3 - k_a / 3) / (p * (1 - p) * (1 / 3 + 1 / 3)) ** 0.5
            a, b = [float(e.fallen) for e in box2d], [float(e.fallen) for e in mujoco]
        else:
            a, b = [samples[c.what](e) for e in box2d], [samples[c.what](e) for e in mujoco]
            expected = welch(a, b)
        assert c.value == pytest.approx(expected, rel=1e-9), c.what
        assert c.box2d.mean == pytest.approx(statistics.fmean(a), rel=1e-12), c.what
        assert c.mujoco.mean == pytest.approx(statistics.fmean(b), rel=1e-12), c.what
        assert c.box2d.n == c.mujoco.n == 3
        assert c.ok == (abs(expected) <= 2.0)
        assert f"{c.statistic} = {expected:+.2f}" in table(compared)


def test_policy_gap_on_a_shipped_walker_and_the_heuristic():
    from comparison.studies.policy_gap import PHASES, one_step_by_phase, replay_falls, walker_runs

    runs = walker_runs("ppo", range(1), 120)
    # The aligned start's zero step counts toward the run's time limit of 120 steps.
    assert len(runs) == 1 and len(runs[0].actions) == 119 and not runs[0].fell
    assert runs[0].leg_contacts.shape == (120, 2)
    phases = one_step_by_phase(runs)
    assert sum(phases[p]["share"] for p in PHASES) == pytest.approx(1.0)
    assert phases["landings"]["per_100_steps"] > 0  # a walk lands its feet
    # The heuristic walker falls on course 0 within 800 steps of Box2D (9 of 20 courses do).
    fallen = [r for r in walker_runs("heuristic", range(3), 800) if r.fell]
    assert fallen, "no Box2D fall to replay"
    row = replay_falls("heuristic", fallen[:1], leads=(10,))["10"]
    # Ten steps before its fall the walker is past saving on both engines (9 of 9 courses).
    assert row == {"box2d_falls": 1, "replays_fell": 1, "controls": 1, "controls_fell": 0}


def test_box2d_steps_splits_only_the_world_step():
    """Split one way, the study's Box2D is Box2D; split two ways or without its time-of-impact
    sub-step it walks otherwise, and every other part of the env (the lidar's RayCast, the
    contact listener, the terrain) still reaches the real world."""
    from comparison.controllers import run_episode
    from comparison.studies.box2d_steps import SplitWorld, box2d_walks

    plain = gym.make("BipedalWalker-v3")
    reference = run_episode(plain, "heuristic", 3, max_steps=150)
    (whole,) = box2d_walks(range(3, 4), splits=1)
    assert whole.ret == run_episode(gym.make("BipedalWalker-v3"), "heuristic", 3).ret
    np.testing.assert_array_equal(whole.observations[:151], reference.observations)
    env = gym.make("BipedalWalker-v3")
    env.unwrapped.world = SplitWorld(env.unwrapped.world, 2)
    split = run_episode(env, "heuristic", 3, max_steps=150)
    assert not np.array_equal(
        split.observations[1:], reference.observations[1 : len(split.observations)]
    )
    assert split.observations[:, 14:].min() < 1.0  # the lidar still sees the ground
    (no_toi,) = box2d_walks(range(3, 4), toi=False)
    assert not np.array_equal(no_toi.observations[:151], reference.observations)
