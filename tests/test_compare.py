"""The comparison report's fast parts: heuristic walker, observation ranges, the report itself."""

import numpy as np
import pytest

from tests.conftest import requires_box2d

pytestmark = requires_box2d

HEURISTIC_SEED = 15  # a seed on which the heuristic walks past 500 steps on PlanarBiped-v1


@pytest.fixture(scope="module")
def results():
    from comparison.controllers import run_controllers

    # Five seeds: with three, whether one index's ranges agree hangs on which one or two of
    # the chaotic heuristic episodes walk (the report's 20 seeds agree on every index).
    return run_controllers([0, 1, 2, 3, 4], log=lambda _: None)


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


def test_same_random_actions_and_fall_flags_on_both(results):
    zero_b = results.get("zero", "BipedalWalker-v3")
    zero_m = results.get("zero", "PlanarBiped-v1")
    # Standing still with motors free: the same episode ends (the walker collapses) on both.
    assert [e.fallen for e in zero_b] == [e.fallen for e in zero_m]
    assert np.all(np.isfinite([e.ret for e in results.get("random", "PlanarBiped-v1")]))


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
    for name in ("dynamics_hull_angle.png", "dynamics_knee_angles.png", "learning_curves.png"):
        assert (tmp_path / name).stat().st_size > 1000
        assert f"]({name})" in text
    assert "heuristic return" in format_summary(summary)
    assert "heuristic over 3 seeds" in format_summary(summary)
    assert "The same check over seeds 0-2" in text
    assert "hardcore: largest fixture vertex gap" in format_summary(summary)
    assert "lidar against Box2D's RayCast, hardcore courses" in format_summary(summary)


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


def test_obstacle_contacts_are_found_and_predicted_one_step_at_a_time():
    from comparison.hardcore import obstacle_one_step_errors

    errors = obstacle_one_step_errors([0, 1, 2])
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


def test_welch_t_and_two_proportion_z_by_hand():
    from comparison.stats import two_proportion_z, welch_t

    a, b = np.array([1.0, 2.0, 3.0, 4.0]), np.array([3.0, 5.0, 7.0])
    # mean 2.5 and 5; sample variances 5/3 and 4: se = sqrt(5/12 + 4/3)
    assert welch_t(a, b) == pytest.approx(2.5 / np.sqrt(5 / 12 + 4 / 3))
    assert welch_t(b, a) == pytest.approx(-welch_t(a, b))
    # 30/100 against 45/100: pooled p 0.375, se sqrt(0.375 * 0.625 * 0.02)
    assert two_proportion_z(30, 100, 45, 100) == pytest.approx(0.15 / np.sqrt(0.375 * 0.625 * 0.02))
    assert two_proportion_z(0, 10, 0, 20) == 0.0 and welch_t(np.ones(3), np.ones(4)) == 0.0


def test_heuristic_comparison_states_each_statistic():
    from comparison.controllers import box2d_in_fresh_envs, run_controllers
    from comparison.stats import compare_episodes, table

    seeds = [0, 1, 2]
    ours = run_controllers(seeds, ("heuristic",), ("PlanarBiped-v1",), log=lambda _: None)
    compared = compare_episodes(box2d_in_fresh_envs(seeds), ours.get("heuristic", "PlanarBiped-v1"))
    assert [c.what for c in compared] == ["return", "fall rate", "distance", "speed (m/s)"]
    assert [c.statistic for c in compared] == ["Welch t", "two-proportion z", "Welch t", "Welch t"]
    assert all(np.isfinite(c.value) for c in compared)
    assert "Welch t = " in table(compared) and "two-proportion z = " in table(compared)


def test_policy_gap_on_a_shipped_walker_and_the_heuristic():
    from comparison.policy_gap import PHASES, one_step_by_phase, replay_falls, walker_runs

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
