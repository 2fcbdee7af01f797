"""benchmarks/solve_time.py's judge: when it evaluates, when it stops, and what its clock counts."""

import math
from argparse import Namespace
from types import SimpleNamespace

import numpy as np
import pytest

pytest.importorskip("yaml", reason="needs PyYAML (RL Zoo's hyperparameters file)")

from agents.config import SPLIT_SEEDS
from agents.evaluate import run_episodes
from benchmarks import solve_time


class StandStill:
    """A policy that holds every motor at zero: it stands, and its episodes run to the limit."""

    deterministic = True

    def __init__(self) -> None:
        self.calls = 0

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        self.calls += 1
        return np.zeros((len(obs), 4))


def judge(max_minutes: float = 10.0, to_end: bool = False) -> solve_time._Harness:
    args = Namespace(eval_every=100, eval_episodes=2, test_episodes=2)
    return solve_time._Harness("PlanarBiped-v1", args, max_minutes, to_end=to_end)


def standing_average(seed: int) -> float:
    """What StandStill averages over the judge's two episodes from ``seed``, played apart."""
    return run_episodes(StandStill(), "PlanarBiped-v1", 2, seed, num_envs=2).summary()["average"]


def test_it_evaluates_only_when_due_and_stops_at_the_target(monkeypatch):
    monkeypatch.setattr(solve_time, "TARGET", -math.inf)  # any average reaches it
    j, policy = judge(), StandStill()
    assert not j.done(99, lambda: policy) and policy.calls == 0
    assert j.done(100, lambda: policy) and policy.calls > 0
    seconds, steps = j.solved_at
    # The clock it reports left the evaluation out: it is the time before the episodes played.
    assert steps == 100 and seconds < j.evaluating_s and j.crossed_at == seconds
    out = j.outcome(policy, 100)
    assert out.steps == 100 and out.minutes == out.crossing_minutes == seconds / 60
    # Validated on the validation episodes, tested on the test episodes: other courses.
    assert out.validation == standing_average(SPLIT_SEEDS["validation"])
    assert out.test == standing_average(SPLIT_SEEDS["test"]) != out.validation


class FakeEpisodes:
    """``run_episodes`` with a given average per episode seed (validation or test)."""

    def __init__(self, averages: dict[int, list[float]]) -> None:
        self.averages = {seed: iter(values) for seed, values in averages.items()}
        self.played: list[tuple[int, object]] = []  # (episode seed, policy) of each call

    def __call__(self, policy, env_id, episodes, seed=SPLIT_SEEDS["test"], num_envs=16):
        self.played.append((seed, policy))
        average = next(self.averages[seed])
        return Namespace(summary=lambda: {"average": average, "passing_rate": 1.0})


def test_a_validation_300_that_the_test_does_not_confirm_is_not_solved(monkeypatch):
    val, test = SPLIT_SEEDS["validation"], SPLIT_SEEDS["test"]
    # Validation crosses at 100 (test 298: no), dips at 200, crosses again at 300 (test 301).
    fake = FakeEpisodes({val: [301.0, 299.0, 302.0], test: [298.0, 301.0, 305.0]})
    monkeypatch.setattr(solve_time, "run_episodes", fake)
    j, policy = judge(), StandStill()
    assert not j.done(100, lambda: policy) and j.solved_at is None
    crossed = j.crossed_at
    assert crossed is not None  # the first crossing is kept ...
    assert not j.done(200, lambda: policy) and j.solved_at is None
    assert j.done(300, lambda: policy) and j.solved_at[1] == 300  # ... the solve is at 300
    out = j.outcome(policy, 300)
    assert out.crossing_minutes == crossed / 60 < out.minutes and out.steps == 300
    assert out.test == 305.0 and "solved at" in out.line() and "first 300 at" in out.line()


def test_training_to_the_end_keeps_the_first_time_it_reached_the_target(monkeypatch):
    monkeypatch.setattr(solve_time, "TARGET", -math.inf)
    j, policy = judge(to_end=True), StandStill()
    assert not j.done(100, lambda: policy) and j.solved_at[1] == 100
    assert not j.done(200, lambda: policy) and j.solved_at[1] == 100  # the first, not the last
    assert [steps for steps, _, _ in j.trace] == [100, 200]
    out = j.outcome(policy, 250)
    assert out.steps == 100 and out.end_steps == 250
    # The walker it ended with was validated at its own step, not taken from 200's evaluation.
    assert j.trace[-1][0] == 250 and out.validation == j.last
    assert "solved at" in out.line() and "stopped at" in out.line()


def test_a_preset_that_validates_ends_with_its_best_validated_walker(monkeypatch):
    val, test = SPLIT_SEEDS["validation"], SPLIT_SEEDS["test"]
    # 305 at 200 is confirmed by the test (303); the walker it ends with is tested again (304).
    fake = FakeEpisodes({val: [290.0, 305.0, 295.0], test: [303.0, 304.0]})
    monkeypatch.setattr(solve_time, "run_episodes", fake)
    bests = []
    args = Namespace(eval_every=100, eval_episodes=2, test_episodes=2)
    j = solve_time._Harness(
        "PlanarBiped-v1", args, 10.0, to_end=True, keep_best=True, on_best=lambda: bests.append(1)
    )
    walkers = [StandStill() for _ in range(3)]
    for steps, walker in zip((100, 200, 300), walkers, strict=True):
        assert not j.done(steps, lambda w=walker: w)
    assert len(bests) == 2  # 290, then 305: two new bests, 295 none
    out = j.outcome(walkers[2], 300)
    assert out.validation == 305.0 and out.end_steps == 300
    assert fake.played[-1] == (test, walkers[1]) and out.test == 304.0  # the best was tested
    assert out.steps == 200  # solved there


def test_a_validating_preset_stopped_at_its_solve_keeps_the_solved_walker(monkeypatch):
    val, test = SPLIT_SEEDS["validation"], SPLIT_SEEDS["test"]
    # 305 first, unconfirmed by the test (295); 302 next, confirmed (301): solved there.
    fake = FakeEpisodes({val: [305.0, 302.0], test: [295.0, 301.0, 301.5]})
    monkeypatch.setattr(solve_time, "run_episodes", fake)
    args = Namespace(eval_every=100, eval_episodes=2, test_episodes=2)
    j = solve_time._Harness("PlanarBiped-v1", args, 10.0, keep_best=True)
    walkers = [StandStill() for _ in range(2)]
    assert not j.done(100, lambda: walkers[0])
    assert j.done(200, lambda: walkers[1]) and j.solved_at[1] == 200
    assert not j.swaps_in_best  # the solved walker, not the higher unconfirmed one
    out = j.outcome(walkers[1], 200)
    assert out.validation == 302.0 and fake.played[-1] == (test, walkers[1])


def test_an_average_below_the_target_goes_on_and_the_cap_stops_it():
    j, policy = judge(), StandStill()
    assert not j.done(100, lambda: policy)  # standing still earns far less than 300
    assert j.next_eval == 200 and j.solved_at is None
    capped = judge(max_minutes=0.0)
    assert capped.done(1, lambda: policy)
    out = capped.outcome(policy, 1)
    assert math.isinf(out.minutes) and "not solved" in out.line()


def test_the_cap_counts_training_time_only(monkeypatch):
    # A clock of its own, so that a loaded machine cannot move the verdicts: a validation
    # takes a minute, the cap is a second of training.
    now = [0.0]
    monkeypatch.setattr(solve_time, "time", SimpleNamespace(perf_counter=lambda: now[0]))

    def a_minute_long(*args, **kwargs):
        now[0] += 60.0
        return run_episodes(*args, **kwargs)

    monkeypatch.setattr(solve_time, "run_episodes", a_minute_long)
    monkeypatch.setattr(solve_time, "TARGET", math.inf)  # never reached
    j = judge(max_minutes=1.0 / 60)
    # The evaluation took far longer than the cap, but off the clock: the run goes on.
    assert not j.done(100, lambda: StandStill()) and j.evaluating_s == 60.0
    now[0] += 0.5  # half a second of training: still under the cap
    assert not j.done(150, lambda: StandStill())
    now[0] += 0.6  # past it
    assert j.done(160, lambda: StandStill())


def test_medians_count_unreached_runs_at_the_cap():
    assert solve_time._median([5.0, math.inf, 7.0], cap=30.0) == 7.0
    assert math.isinf(solve_time._median([5.0, math.inf, math.inf], cap=30.0))
    assert solve_time._ratio(math.inf, 6.0, cap=30.0).startswith("> 5.00x")
    assert solve_time._ratio(24.0, 6.0, cap=30.0) == "4.00x"


def test_ours_trains_to_the_end_past_the_target_and_keeps_its_run(tmp_path, monkeypatch):
    monkeypatch.setattr(solve_time, "TARGET", -math.inf)  # reached at the first evaluation
    args = Namespace(
        preset="solve", env_threads=1, torch_threads=1, total_steps=8192, keep=tmp_path,
        train_to_end=True, max_minutes=10.0, eval_every=4096, eval_episodes=2, test_episodes=2,
    )  # fmt: skip
    out = solve_time.ours("PlanarBiped-v1", args, seed=5)
    assert out.steps == 4096 and math.isfinite(out.minutes)  # the first time it got there
    assert out.end_steps == 8192 and out.end_minutes >= out.minutes  # and it trained on
    run = tmp_path / "solve-seed5"
    assert (run / "checkpoint.pt").exists()
    # The reported scores are the kept walker's, on the validation and the test episodes.
    from agents.evaluate import load_policy

    kept, _ = load_policy(run)
    for seed, score in (
        (SPLIT_SEEDS["validation"], out.validation),
        (SPLIT_SEEDS["test"], out.test),
    ):
        assert (
            score == run_episodes(kept, "PlanarBiped-v1", 2, seed, num_envs=2).summary()["average"]
        )
    assert len((run / "updates.csv").read_text().splitlines()) == 1 + 2  # header, two updates
