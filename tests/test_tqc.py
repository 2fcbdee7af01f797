"""The off-policy learner (agents.tqc): what it sees of the envs, its walker in the agents'
format, and a run that is killed and goes on."""

import math
import shutil
import sys

import gymnasium as gym
import numpy as np
import pytest
import torch

pytest.importorskip("sb3_contrib", reason='needs sb3-contrib (pip install -e ".[zoo]")')

from agents import tqc  # noqa: E402
from agents.checkpoint import (  # noqa: E402
    BEST_NAME,
    CHECKPOINT_NAME,
    TQC_LOG_ALPHA,
    TQC_LOG_STD,
    export_policy,
    load_checkpoint,
)
from agents.config import SPLIT_SEEDS, get_preset  # noqa: E402
from agents.errors import CheckpointError, UsageError  # noqa: E402
from agents.evaluate import evaluate, load_policy  # noqa: E402
from agents.plot import read_columns  # noqa: E402
from agents.tqc import STATE_PREFIX, TQC, LearnerView, TQCRun  # noqa: E402
from agents.tqc_actor import agents_actor  # noqa: E402
from agents.train import resume, train  # noqa: E402
from agents.vecenv import make_vector_env  # noqa: E402
from bipedal_mj.sb3 import PlanarBipedVecEnv  # noqa: E402

ENV = "PlanarBiped-v1"


def view_and_twin(k: int, fall_reward: float | None, n: int = 3):
    """A LearnerView and a plain adapter over envs with the same seeds."""
    make = lambda: PlanarBipedVecEnv(make_vector_env(ENV, n, seed=5))  # noqa: E731
    return LearnerView(make(), k, fall_reward), make()


def test_learner_view_stacks_shapes_rewards_and_logs_the_envs_returns():
    k, n = 3, 3
    view, twin = view_and_twin(k, fall_reward=-7.0, n=n)
    stacked, raw = view.reset(), twin.reset()
    frames = [[o] * k for o in raw]  # the stacks by hand: a new episode fills every slot
    assert view.observation_space.shape == (24 * k,)
    np.testing.assert_array_equal(stacked, [np.concatenate(f) for f in frames])
    rng = np.random.default_rng(0)
    returns, ended = np.zeros(n), []
    for _ in range(400):
        actions = rng.uniform(-1, 1, (n, 4)).astype(np.float32)
        view.step_async(actions)
        twin.step_async(actions)
        stacked, shaped, dones, infos = view.step_wait()
        raw, reward, twin_dones, twin_infos = twin.step_wait()
        np.testing.assert_array_equal(dones, twin_dones)
        returns += reward
        for i in range(n):
            if dones[i]:
                last = [*frames[i][1:], twin_infos[i]["terminal_observation"]]
                np.testing.assert_array_equal(
                    infos[i]["terminal_observation"], np.concatenate(last)
                )
                fell = bool(twin_infos[i]["fallen"])
                assert shaped[i] == (-7.0 if fell else reward[i])
                ended.append((returns[i], fell))
                returns[i], frames[i] = 0.0, [raw[i]] * k
            else:
                assert shaped[i] == reward[i]
                frames[i] = [*frames[i][1:], raw[i]]
        np.testing.assert_array_equal(stacked, [np.concatenate(f) for f in frames])
    assert any(fell for _, fell in ended), "random actions should fall within 400 steps"
    logged = [(ep.ret, ep.fallen) for ep in view.finished]
    assert len(logged) == len(ended) and view.episodes == len(ended)
    np.testing.assert_allclose([r for r, _ in logged], [r for r, _ in ended], rtol=1e-6)
    assert [f for _, f in logged] == [f for _, f in ended]  # the env's return, not the shaped
    view.close()
    twin.close()


def test_agents_actor_is_the_tqc_actors_deterministic_action():
    view, twin = view_and_twin(2, None, n=1)
    twin.close()
    cfg = get_preset("tqc").replace(actor_hidden=(32, 16), obs_history=2)
    model = TQC("MlpPolicy", view, policy_kwargs={"net_arch": [32, 16]}, seed=0, device="cpu")
    obs = np.random.default_rng(1).normal(size=(64, 48)).astype(np.float32)
    want, _ = model.predict(obs, deterministic=True)
    with torch.no_grad():
        got = agents_actor(model, cfg, 48, 4)(torch.from_numpy(obs)).numpy()
    np.testing.assert_allclose(got, want, atol=1e-6)
    view.close()


def tiny(**changes):
    return (
        get_preset("tqc")
        .replace(
            env_id=ENV, num_envs=2, total_steps=300, learning_starts=100, buffer_size=1000,
            actor_hidden=(32, 32), critic_hidden=(32, 32), minibatch_size=32,
            validate_every=150, validate_episodes=2, checkpoint_every=1e6, torch_threads=1,
            env_threads=1, obs_history=2, fall_reward=-10.0,
        )
        .replace(**changes)
        .validate()
    )  # fmt: skip


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("tqc") / "run"
    train(tiny(), run_dir, progress=False, log=lambda _: None)  # dispatches on the algo
    return run_dir


def test_a_run_saves_a_walker_that_evaluates_as_it_validated(tiny_run):
    payload = load_checkpoint(tiny_run / CHECKPOINT_NAME)
    assert payload["algo"] == "tqc" and payload["counters"]["global_step"] == 300
    assert (tiny_run / payload["tqc_state"] / "model.zip").exists()
    assert [p.name for p in tiny_run.glob(f"{STATE_PREFIX}*")] == [payload["tqc_state"]]
    rows = read_columns(tiny_run / "validation.csv")
    assert list(rows["global_step"]) == [150, 300]
    best = rows["average"][rows["best"] == 1][-1]
    # The run directory plays its best.pt, the agents' Policy with the stack of 2.
    result = evaluate(tiny_run, 2, seed=SPLIT_SEEDS["validation"], env_id=ENV)
    assert result.summary()["average"] == pytest.approx(best, abs=1e-4)


def test_the_replay_buffer_holds_the_stacks_and_the_shaped_falls(tiny_run):
    state = tiny_run / load_checkpoint(tiny_run / CHECKPOINT_NAME)["tqc_state"]
    model = TQC.load(state / "model.zip", device="cpu")
    model.load_replay_buffer(state / "replay_buffer.pkl")
    buf = model.replay_buffer
    size = buf.pos  # 300 steps of 2 envs: 150 rows, none overwritten
    assert size == 150 and not buf.full
    obs, nxt = buf.observations[:size], buf.next_observations[:size]
    ended = buf.dones[:size].astype(bool)
    fell = ended & ~buf.timeouts[:size].astype(bool)
    assert fell.any(), "the tiny run's walkers should fall"
    np.testing.assert_array_equal(buf.rewards[:size][fell], -10.0)  # fall_reward, not -100
    # Each next stack is the stack shifted by one frame; after a step that went on it is the
    # next row's stack, and a new episode's stack holds its first observation twice.
    np.testing.assert_array_equal(nxt[..., :24], obs[..., 24:])
    on = ~ended[:-1]
    np.testing.assert_array_equal(nxt[:-1][on], obs[1:][on])
    starts = obs[1:][ended[:-1]]
    np.testing.assert_array_equal(starts[..., :24], starts[..., 24:])


def test_updates_rows_and_validations_do_not_move_the_run(tiny_run, tmp_path, monkeypatch):
    monkeypatch.setattr(tqc, "LOG_EVERY", 50)
    run_dir = tmp_path / "run"
    train(tiny(validate_every=0), run_dir, progress=False, log=lambda _: None)
    rows = read_columns(run_dir / "updates.csv")
    # None at 50 and 100: SB3's first gradient step comes after learning_starts (100) steps.
    assert list(rows["global_step"]) == [150, 200, 250, 300]
    assert np.isfinite(rows["entropy"]).all() and np.isfinite(rows["value"]).all()
    assert np.isnan(rows["advantage"]).all()  # PPO's alone
    # The same networks as the run that logged no rows (10k steps a row) and validated.
    ours, theirs = load_model(run_dir), load_model(tiny_run)
    for key, value in theirs.policy.state_dict().items():
        torch.testing.assert_close(ours.policy.state_dict()[key], value, rtol=0, atol=0)


def warm(**changes):
    """A tiny run that starts from the shipped walker ppo (256-128, standardized)."""
    return tiny(init_from="ppo", actor_hidden=(256, 128), **changes)


@pytest.mark.parametrize("obs_history", [1, 2])
def test_a_warm_started_actor_plays_as_the_walker_it_started_from(tmp_path, obs_history):
    run = TQCRun.start(warm(obs_history=obs_history), tmp_path / "run", log=lambda _: None)
    walker, _ = load_policy("ppo")
    env = gym.make(ENV)
    obs, _ = env.reset(seed=3)
    frames = [obs] * obs_history  # a new episode's stack holds its first observation k times
    try:
        for _ in range(200):
            want = walker(obs[None])[0]
            stack = np.concatenate(frames)[None]
            got, _ = run.model.predict(stack, deterministic=True)
            np.testing.assert_allclose(got[0], want, atol=1e-5)  # the statistics folded in
            _, log_std, _ = run.model.actor.get_action_dist_params(torch.as_tensor(stack))
            np.testing.assert_array_equal(log_std[0].detach(), walker.actor.log_std.detach())
            obs, _, terminated, truncated, _ = env.step(want)
            frames = [*frames[1:], obs]
            assert not (terminated or truncated)
    finally:
        run.close()
        env.close()


def test_a_frozen_actor_stays_the_walker_while_the_critics_learn(tmp_path, monkeypatch):
    seen = {}  # gradient steps so far -> the actor, alpha and critic then
    original = TQCRun.between_steps

    def watched(self):
        model = self.model
        seen[model._n_updates] = (
            {k: v.clone() for k, v in model.actor.state_dict().items()},
            model.log_ent_coef.item(),
            {k: v.clone() for k, v in model.critic.state_dict().items()},
        )
        original(self)

    monkeypatch.setattr(TQCRun, "between_steps", watched)
    train(warm(actor_frozen_steps=40, ent_coef_init=0.05), tmp_path / "run", progress=False)
    actor, alpha, critic = seen[0]
    assert alpha == pytest.approx(math.log(0.05))  # where ent_coef_init puts it
    for updates in range(1, 41):  # still for 40 gradient steps, the critics learning
        assert all(torch.equal(seen[updates][0][k], v) for k, v in actor.items())
        assert seen[updates][1] == alpha
    assert all(not torch.equal(seen[40][2][k], v) for k, v in critic.items())
    moved, moved_alpha, _ = seen[41]  # then free
    assert any(not torch.equal(moved[k], v) for k, v in actor.items()) and moved_alpha != alpha


def test_a_tqc_walker_starts_a_run_with_its_policy_and_critics(tiny_run, tmp_path):
    """A run's next stage on courses of its own: the walker's actor with its log-sigma head,
    its quantile critics (as the targets too) and its entropy coefficient; a new buffer."""
    walker = tiny_run / CHECKPOINT_NAME  # the state at 300 steps, whose model.zip is at hand
    cfg = tiny(init_from=str(walker), env_kwargs={"terrain_roughness": 0.5})
    run = TQCRun.start(cfg, tmp_path / "run", log=lambda _: None)
    try:
        old, new = load_model(tiny_run), run.model
        for part in ("actor", "critic"):
            for key, value in getattr(old, part).state_dict().items():
                assert torch.equal(getattr(new, part).state_dict()[key], value), (part, key)
        for key, value in old.critic.state_dict().items():
            assert torch.equal(new.critic_target.state_dict()[key], value)
        assert new.log_ent_coef.item() == old.log_ent_coef.item()
        assert new.replay_buffer.pos == 0 and not new.replay_buffer.full
    finally:
        run.close()


def test_a_tqc_walker_keeps_its_parts_when_shipped(tiny_run, tmp_path):
    shipped = load_checkpoint(export_policy(tiny_run / BEST_NAME, tmp_path / "walker.pt"))
    best = load_checkpoint(tiny_run / BEST_NAME)
    assert torch.equal(shipped[TQC_LOG_ALPHA], best[TQC_LOG_ALPHA])
    assert all(torch.equal(v, best[TQC_LOG_STD][k]) for k, v in shipped[TQC_LOG_STD].items())
    # One saved before the parts were kept starts with sigma 1 and ent_coef_init.
    del shipped[TQC_LOG_STD], shipped[TQC_LOG_ALPHA]
    torch.save(shipped, tmp_path / "older.pt")
    cfg = tiny(init_from=str(tmp_path / "older.pt"), ent_coef_init=0.05)
    run = TQCRun.start(cfg, tmp_path / "run", log=lambda _: None)
    try:
        head = run.model.actor.log_std.state_dict()
        assert not head["weight"].any() and not head["bias"].any()
        assert run.model.log_ent_coef.item() == pytest.approx(math.log(0.05))
    finally:
        run.close()


def test_a_tqc_walker_starts_no_run_of_other_critics(tiny_run, tmp_path):
    def start(cfg):
        with pytest.raises(CheckpointError) as refused:
            TQCRun.start(cfg, tmp_path / "run", log=lambda _: None)
        return str(refused.value)

    assert "--critic-hidden 16 16" in start(tiny(init_from=str(tiny_run), critic_hidden=(16, 16)))
    assert "--obs-history 1" in start(tiny(init_from=str(tiny_run), obs_history=1))
    # The actor of a walker without memory widens to a stack; its critics would not.
    flat = tmp_path / "flat"
    flat_cfg = tiny(obs_history=1, total_steps=150, validate_every=0)
    train(flat_cfg, flat, progress=False, log=lambda _: None)
    message = start(tiny(init_from=str(flat), obs_history=2))
    assert "critics (1 observations" in message and "same only (--obs-history 2" in message


@pytest.mark.parametrize(
    "spoil",
    [
        {"tqc_log_std": {"weight": torch.zeros(4, 32)}},
        {"tqc_log_std": {"weight": torch.zeros(3, 32), "bias": torch.zeros(3)}},
        {"tqc_log_ent_coef": torch.tensor([float("nan")])},
        {"tqc_log_ent_coef": "0.1"},
    ],
)
def test_a_tqc_walker_with_a_spoiled_head_is_refused(tiny_run, tmp_path, spoil):
    payload = torch.load(tiny_run / BEST_NAME, weights_only=True)
    payload.update(spoil)
    torch.save(payload, tmp_path / "spoiled.pt")
    with pytest.raises(CheckpointError, match="not a tqc walker's log-sigma head .4 x 32"):
        load_checkpoint(tmp_path / "spoiled.pt")


def mean_distance(actor, walker, states):
    with torch.no_grad():
        return float((actor(states) - walker(states)).square().mean())


@pytest.fixture(scope="module")
def anchored_pair(tmp_path_factory):
    """Two runs from ppo, 300 steps (100 gradient steps, the first 50 frozen), with and
    without the anchor (a strong one: the tiny run's |Q| is near 0.3):
    each run's final actor, the walker it started from, and the buffer's states."""
    out = {}
    for coef in (0.0, 100.0):
        cfg = warm(anchor_coef=coef, actor_frozen_steps=50)
        run = TQCRun.start(cfg, tmp_path_factory.mktemp("tqc") / "run", log=lambda _: None)
        try:
            walker = run.walker_actor()
            run.learn()
            buffer = run.model.replay_buffer
            states = torch.as_tensor(buffer.observations[: buffer.pos].reshape(-1, 48))
            out[coef] = run.walker_actor(), walker, states, run.anchor, run.run_dir
        finally:
            run.close()
    return out


def test_the_anchor_holds_the_actor_near_the_walker_it_started_from(anchored_pair):
    free, walker, states, anchor, _ = anchored_pair[0.0]
    held, walker_too, _, held_anchor, _ = anchored_pair[100.0]
    assert anchor is None  # anchor_coef 0: no term, no hooks
    assert all(torch.equal(v, walker_too.state_dict()[k]) for k, v in walker.state_dict().items())
    far, near = mean_distance(free, walker, states), mean_distance(held, walker, states)
    assert near < far / 4, (near, far)  # the same run but for the term
    assert near > 1e-4  # held, not frozen: the critics still move it
    assert held_anchor.distance(states) == pytest.approx(near, rel=1e-5)


def test_an_anchored_run_resumes_with_its_anchor(anchored_pair, tmp_path):
    _, walker, _, _, run_dir = anchored_pair[100.0]
    saved = load_checkpoint(run_dir / CHECKPOINT_NAME)["anchor"]
    assert all(torch.equal(saved[k], v) for k, v in walker.state_dict().items())
    copy = tmp_path / "run"
    shutil.copytree(run_dir, copy)
    assert resume(copy, 360, progress=False, log=lambda _: None)["global_step"] == 360
    again = load_checkpoint(copy / CHECKPOINT_NAME)["anchor"]
    assert all(torch.equal(again[k], v) for k, v in saved.items())  # the walker, not the actor
    for spoil, message in [(None, "holds no anchor"), ({"net.0.weight": 1}, "anchor does not fit")]:
        payload = load_checkpoint(copy / CHECKPOINT_NAME)
        if spoil is None:
            del payload["anchor"]
        else:
            payload["anchor"] = spoil
        torch.save(payload, copy / CHECKPOINT_NAME)
        with pytest.raises(CheckpointError, match=message):
            resume(copy, 400, progress=False, log=lambda _: None)


def test_the_anchor_weight_falls_after_the_frozen_steps(tmp_path):
    cfg = warm(anchor_coef=0.4, anchor_steps=100, actor_frozen_steps=20)
    run = TQCRun.start(cfg, tmp_path / "run", log=lambda _: None)
    try:
        weights = [run.anchor.weight(n) for n in (0, 19, 20, 70, 120, 500)]
        assert weights == pytest.approx([0.0, 0.0, 0.4, 0.2, 0.0, 0.0])
        # An actor step without the critic's Q(s, pi(s)) before it is not TQC.train's: said so.
        run.model._n_updates = 20
        with pytest.raises(RuntimeError, match="TQC.train is not the one"):
            run.model.actor.optimizer.step()
    finally:
        run.close()


def test_a_walker_that_does_not_fit_is_refused_as_a_start(tmp_path):
    with pytest.raises(CheckpointError, match="does not fit this run's .--actor-hidden 32 32"):
        TQCRun.start(tiny(init_from="ppo"), tmp_path / "run", log=lambda _: None)


def test_a_tqc_walker_refuses_stochastic_play_and_ppo_starts(tiny_run, tmp_path):
    with pytest.raises(UsageError, match="deterministically only"):
        load_policy(tiny_run / BEST_NAME, deterministic=False)
    cfg = get_preset("solve").replace(init_from=str(tiny_run / BEST_NAME), total_steps=4096)
    with pytest.raises(CheckpointError, match="quantile critics"):
        train(cfg, tmp_path / "ppo", progress=False, log=lambda _: None)


# The runs killed and resumed: a fresh one, and one warm-started and anchored from the 20th
# of its 150 gradient steps.
KILLED = {
    "fresh": lambda: tiny(total_steps=400),
    "anchored": lambda: warm(total_steps=400, anchor_coef=100.0, actor_frozen_steps=20),
}


@pytest.fixture(scope="module")
def whole_runs(tmp_path_factory):
    """The runs the killed ones are held against, by KILLED's names: never stopped."""
    done = {}

    def whole(kind):
        if kind not in done:
            done[kind] = tmp_path_factory.mktemp("tqc") / kind
            train(KILLED[kind](), done[kind], progress=False, log=lambda _: None)
        return done[kind]

    return whole


def validated_at(run_dir, best_only=False):
    path = run_dir / "validation.csv"
    rows = read_columns(path) if path.exists() else {"global_step": [], "best": []}
    return [s for s, b in zip(rows["global_step"], rows["best"], strict=True) if b or not best_only]


# Saved during the uniform actions before learning_starts (100), and after them; and saved
# only by a best validation (the first, at 150, always is).
@pytest.mark.parametrize(
    ("kind", "saved_at", "killed_at"),
    [("fresh", 60, 80), ("fresh", 200, 310), ("anchored", 200, 310), ("fresh", None, 160)],
)
def test_a_killed_run_goes_on_as_if_never_stopped(
    whole_runs, tmp_path, monkeypatch, kind, saved_at, killed_at
):
    run_dir, whole_run = tmp_path / "run", whole_runs(kind)
    original = TQCRun.between_steps

    def killed(self):  # saves, then logs on (a validation at 150 and 300) until killed
        original(self)
        if self.view.global_step == saved_at:
            self.save()
        if self.view.global_step == killed_at:
            raise KeyboardInterrupt

    monkeypatch.setattr(TQCRun, "between_steps", killed)
    with pytest.raises(KeyboardInterrupt):
        train(KILLED[kind](), run_dir, progress=False, log=lambda _: None)
    monkeypatch.undo()
    assert validated_at(run_dir) == [s for s in (150, 300) if s <= killed_at]
    # A best validation saves the run with its best.pt: a resume never starts before it.
    last_saved = max([saved_at or 0, *validated_at(run_dir, best_only=True)])
    assert load_checkpoint(run_dir / CHECKPOINT_NAME)["counters"]["global_step"] == last_saved
    (run_dir / f".{STATE_PREFIX}000000000999.partial").mkdir()  # a save that was killed
    summary = resume(run_dir, progress=False, log=lambda _: None)
    assert summary["global_step"] == 400
    payload = load_checkpoint(run_dir / CHECKPOINT_NAME)
    assert payload["counters"]["global_step"] == 400
    model = TQC.load(run_dir / payload["tqc_state"] / "model.zip", device="cpu")
    assert model.num_timesteps == 400
    assert [p.name for p in run_dir.glob("*state*")] == [payload["tqc_state"]]
    episodes = read_columns(run_dir / "episodes.csv")["episode"]
    assert list(episodes) == list(range(1, len(episodes) + 1))  # numbered on, none twice
    # What the killed session logged after its last save was dropped and logged again once.
    assert validated_at(run_dir) == [150, 300, 400]
    # And it went on as the run that was never killed: the same episodes, the same networks.
    for name in ("episodes.csv", "validation.csv"):
        ours, theirs = read_columns(run_dir / name), read_columns(whole_run / name)
        for column in ("global_step", "return" if name == "episodes.csv" else "average"):
            np.testing.assert_array_equal(ours[column], theirs[column])
    twin = load_model(whole_run)
    for key, value in twin.policy.state_dict().items():
        torch.testing.assert_close(model.policy.state_dict()[key], value, rtol=0, atol=0)
    assert model.log_ent_coef.item() == twin.log_ent_coef.item()


def load_model(run_dir):
    """The TQC model a run's checkpoint names."""
    return TQC.load(run_dir / load_checkpoint(run_dir / CHECKPOINT_NAME)["tqc_state"] / "model.zip")


def test_a_finished_run_extended_by_steps_goes_on(tiny_run, tmp_path):
    run_dir = tmp_path / "run"
    shutil.copytree(tiny_run, run_dir)
    before = load_checkpoint(run_dir / CHECKPOINT_NAME)["tqc_state"]
    resume(run_dir, 300, progress=False, log=lambda _: None)  # done: the named state stays
    assert load_checkpoint(run_dir / CHECKPOINT_NAME)["tqc_state"] == before
    resume(run_dir, 360, progress=False, log=lambda _: None)
    payload = load_checkpoint(run_dir / CHECKPOINT_NAME)
    assert payload["counters"]["global_step"] == 360
    assert [p.name for p in run_dir.glob("*state*")] == [payload["tqc_state"]]
    # A checkpoint without the generators' states (as written before they were) goes on too.
    del payload["rng"]
    torch.save(payload, run_dir / CHECKPOINT_NAME)
    assert resume(run_dir, 400, progress=False, log=lambda _: None)["global_step"] == 400


@pytest.mark.parametrize(
    "spoil",
    ["missing", "garbage", "no buffer", "bad name", "view", "lengths", "no view", "no env state",
     "rng", "action rng"],
)  # fmt: skip
def test_a_run_whose_state_is_spoiled_is_refused_by_name(tiny_run, tmp_path, spoil):
    run_dir = tmp_path / "run"
    shutil.copytree(tiny_run, run_dir)
    payload = load_checkpoint(run_dir / CHECKPOINT_NAME)
    state = run_dir / payload["tqc_state"]
    if spoil == "missing":
        shutil.rmtree(state)
    elif spoil == "garbage":
        (state / "model.zip").write_bytes(b"PK\x03\x04 not a zip at all")
    elif spoil == "no buffer":
        (state / "replay_buffer.pkl").unlink()
    elif spoil == "bad name":
        payload["tqc_state"] = "../elsewhere"
        torch.save(payload, run_dir / CHECKPOINT_NAME)
    else:
        if spoil == "view":
            payload["view"]["frames"] = payload["view"]["frames"][:, :1]  # a stack of 1, not 2
        elif spoil == "lengths":  # numpy cannot take it
            payload["view"]["lengths"] = payload["view"]["lengths"].to(torch.bfloat16)
        elif spoil == "no view":
            del payload["view"]
        elif spoil == "no env state":
            del payload["env_state"]
        elif spoil == "rng":
            payload["rng"]["torch"] = torch.zeros(3, dtype=torch.uint8)
        else:
            payload["rng"]["actions"] = {"bit_generator": "PCG64", "state": "spoiled"}
        torch.save(payload, run_dir / CHECKPOINT_NAME)
    match = (
        "TQC state|no replay_buffer|no model.zip|no TQC|view is not the state|rng does not"
        "|not a run's state"
    )
    if spoil == "missing":
        match = "which is not there.*--init-from"
    with pytest.raises(CheckpointError, match=match):
        resume(run_dir, 400, progress=False, log=lambda _: None)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"critic_lr": 1e-3}, "one learning rate"),
        ({"normalize_obs": True}, "--no-normalize-obs"),
        ({"normalize_rewards": True}, "--no-normalize-rewards"),
        ({"top_quantiles_to_drop": 25}, "top_quantiles_to_drop"),
        ({"tau": 0.0}, "tau"),
        ({"learning_starts": -1}, "learning_starts"),
        ({"buffer_size": 0}, "buffer_size"),
        ({"actor_frozen_steps": -1}, "actor_frozen_steps"),
        ({"actor_frozen_steps": True}, "actor_frozen_steps"),
        ({"ent_coef_init": 0.0}, "ent_coef_init"),
        ({"anchor_coef": 0.4}, "give --init-from"),
        ({"anchor_coef": -0.1, "init_from": "ppo"}, "anchor_coef"),
        ({"anchor_steps": -1}, "anchor_steps"),
        ({"anchor_steps": 100, "init_from": "ppo"}, "give it too"),
        ({"algo": "ppo", "anchor_steps": 100}, "TQC's; ppo takes"),
        ({"algo": "ppo", "anchor_coef": 0.4, "init_from": "ppo"}, "TQC's; ppo takes"),
        ({"algo": "ppo", "actor_frozen_steps": 10}, "TQC's; ppo takes"),
        ({"ent_coef": 0.01}, "drop --ent-coef"),
        ({"target_kl": 0.03}, "drop --target-kl"),
    ],
)
def test_config_refuses_what_tqc_cannot_do(changes, message):
    with pytest.raises(UsageError, match=message):
        tiny(**changes)


@pytest.mark.parametrize(
    ("critic", "message"),
    [({}, "critic is not a dict"), ({"qf0.0.weight": torch.tensor([float("nan")])}, "non-finite")],
)
def test_a_tqc_walker_with_a_spoiled_critic_is_refused(tiny_run, tmp_path, critic, message):
    payload = torch.load(tiny_run / BEST_NAME, weights_only=True)
    payload["critic"] = critic
    torch.save(payload, tmp_path / "spoiled.pt")
    with pytest.raises(CheckpointError, match=message):
        load_checkpoint(tmp_path / "spoiled.pt")


def test_without_sb3_contrib_a_tqc_run_says_how_to_get_it(tmp_path, monkeypatch):
    monkeypatch.delitem(sys.modules, "agents.tqc")
    monkeypatch.setitem(sys.modules, "sb3_contrib", None)  # as if not installed
    with pytest.raises(UsageError, match=r'pip install -e "\.\[zoo\]"'):
        train(tiny(), tmp_path / "run", progress=False, log=lambda _: None)
    assert not (tmp_path / "run").exists()
