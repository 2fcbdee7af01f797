"""Integration tests: training runs, resume, determinism, evaluation, CLI errors."""

import csv
import json
import math
import shutil
import statistics
import time

import gymnasium as gym
import numpy as np
import pytest
import torch

from agents.checkpoint import load_checkpoint, load_module_state
from agents.cli import main
from agents.config import SPLIT_SEEDS, get_preset
from agents.errors import CheckpointError, UsageError
from agents.networks import Actor, Critic
from agents.normalizer import RunningNormalizer
from agents.rollout import RolloutBuffer, RolloutCollector
from agents.train import Run, resume, train
from agents.vecenv import (
    NATIVE_VECTOR_ENTRY_POINT,
    get_env_state,
    make_vector_env,
    register_envs,
    resume_env_episodes,
)
from bipedal_mj.vector import PlanarBipedVectorEnv

torch.set_num_threads(1)


ENV = "PlanarBiped-v1"


def test_agents_find_planar_biped_registered_with_its_native_vector_env():
    # These tests train and evaluate on PlanarBiped-v1 only: were its registration broken, they
    # must fail here (and wherever they make it), not quietly run on Box2D's walker instead.
    register_envs()
    spec = gym.spec(ENV)
    assert spec.entry_point == "bipedal_mj.env:PlanarBipedEnv"
    assert spec.vector_entry_point == NATIVE_VECTOR_ENTRY_POINT
    assert spec.max_episode_steps == 1600
    envs = make_vector_env(ENV, 2, seed=0)
    try:
        assert isinstance(envs.unwrapped, PlanarBipedVectorEnv), type(envs.unwrapped)
    finally:
        envs.close()


def _cfg(**changes):
    return get_preset("study").replace(env_id=ENV, **changes)


def _params(run_dir) -> dict[str, torch.Tensor]:
    payload = load_checkpoint(run_dir / "checkpoint.pt")  # the latest, where a run validates
    out = {f"actor.{k}": v for k, v in payload["actor"].items()}
    out.update({f"critic.{k}": v for k, v in payload["critic"].items()})
    if payload["icm"] is not None:
        out.update({f"icm.{k}": v for k, v in payload["icm"].items()})
    return out


def _episodes(run_dir) -> list[tuple]:
    with open(run_dir / "episodes.csv", newline="") as f:
        return [
            (r["episode"], r["global_step"], r["return"], r["length"]) for r in csv.DictReader(f)
        ]


@pytest.mark.parametrize("algo", ["ppo", "ppo-icm"])
def test_cli_training_smoke_run(tmp_path, algo, capsys):
    out = tmp_path / "run"
    rc = main(
        [
            "train",
            "--algo",
            algo,
            "--env",
            ENV,
            "--steps",
            "3000",
            "--seed",
            "1",
            "--out",
            str(out),
            "--no-progress",
        ]
    )
    assert rc == 0
    names = {p.name for p in out.iterdir()}
    assert {"config.json", "checkpoint.pt", "episodes.csv", "updates.csv"} <= names
    assert any(n.startswith("events.out.tfevents") for n in names)
    config = json.loads((out / "config.json").read_text())
    assert config["algo"] == algo and config["env_id"] == ENV and config["gamma"] == 0.95
    payload = load_checkpoint(out)
    assert payload["counters"]["global_step"] == 3072  # rounded up to whole 1024-step updates
    assert payload["counters"]["updates"] == 3
    with open(out / "updates.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 3 and all(np.isfinite(float(r["value_loss"])) for r in rows)
    if algo == "ppo-icm":
        assert float(rows[-1]["intrinsic_reward"]) > 0 and payload["icm"] is not None
    assert "steps/s" in capsys.readouterr().out


class _Killed(Exception):
    pass


def _kill_after(updates: int):
    def hook(row: dict) -> None:
        if row["update"] == updates:
            raise _Killed

    return hook


@pytest.mark.parametrize(("algo", "obs_history"), [("ppo", 1), ("ppo-icm", 1), ("ppo", 3)])
def test_resume_equals_uninterrupted(tmp_path, algo, obs_history):
    # The curiosity run also anneals its learning rates; the plain ones scale their rewards and
    # choose their walker on validation episodes; one has memory (its stacks carry over).
    icm = algo == "ppo-icm"
    cfg = _cfg(
        algo=algo,
        obs_history=obs_history,
        icm_variant="pathak" if icm else "forward",
        total_steps=4096,
        anneal_lr=icm,
        normalize_rewards=not icm,
        validate_every=0 if icm else 2048,
        validate_episodes=2,
        checkpoint_every=0.0,
    )
    train(cfg, tmp_path / "straight", progress=False)
    with pytest.raises(_Killed):  # killed after 2 of 4 updates, each one checkpointed
        train(cfg, tmp_path / "split", progress=False, on_update=_kill_after(2))
    mid = _params(tmp_path / "split")
    train(cfg, tmp_path / "split", resume=True, progress=False)
    a, b = _params(tmp_path / "straight"), _params(tmp_path / "split")
    assert a.keys() == b.keys()
    for k in a:
        assert torch.equal(a[k], b[k]), k
    assert any(not torch.equal(a[k], mid[k]) for k in a)  # the resumed half did train
    assert _episodes(tmp_path / "straight") == _episodes(tmp_path / "split")
    if not icm:  # the same validations, and the same walker chosen
        straight, split = (tmp_path / name / "validation.csv" for name in ("straight", "split"))
        assert [r[1] for r in _validations(straight)] == ["2048", "4096"]
        assert _validations(straight) == _validations(split)
        a, b = (_params_of(tmp_path / name / "best.pt") for name in ("straight", "split"))
        assert all(torch.equal(a[k], b[k]) for k in a)


def _validations(path) -> list[tuple]:
    with open(path, newline="") as f:
        return [(r["update"], r["global_step"], r["average"], r["best"]) for r in csv.DictReader(f)]


def _params_of(checkpoint) -> dict[str, torch.Tensor]:
    payload = load_checkpoint(checkpoint)
    return {f"{part}.{k}": v for part in ("actor", "critic") for k, v in payload[part].items()}


def test_the_runs_clock_leaves_its_validations_out(tmp_path, monkeypatch):
    from agents.validation import Validation

    play = Validation.play

    def slow_play(self, actor, normalizer):  # each validation takes a second longer
        time.sleep(1.0)
        return play(self, actor, normalizer)

    monkeypatch.setattr(Validation, "play", slow_play)
    cfg = _cfg(total_steps=2048, validate_every=1024, validate_episodes=2)
    began = time.monotonic()
    summary = train(cfg, tmp_path / "run", progress=False)
    wall = time.monotonic() - began
    with open(tmp_path / "run" / "updates.csv", newline="") as f:
        clock = float(list(csv.DictReader(f))[-1]["time_s"])
    with open(tmp_path / "run" / "validation.csv", newline="") as f:
        seconds = [float(r["seconds"]) for r in csv.DictReader(f)]
    assert len(seconds) == 2 and min(seconds) >= 1.0
    assert clock <= wall - 2.0 and summary["train_seconds"] <= wall - 2.0
    assert summary["validation_seconds"] == pytest.approx(sum(seconds), abs=1e-3)


def test_a_new_run_clears_the_walker_a_run_killed_before_its_first_checkpoint_left(tmp_path):
    cfg = _cfg(total_steps=2048, validate_every=1024, validate_episodes=2, checkpoint_every=1e9)
    run_dir = tmp_path / "run"
    with pytest.raises(_Killed):  # validated at 1024 (best.pt), killed before any checkpoint
        train(cfg, run_dir, progress=False, on_update=_kill_after(1))
    (run_dir / "checkpoint.pt").unlink()  # the best's own checkpoint, as if never written
    assert (run_dir / "best.pt").exists()
    train(cfg.replace(seed=5, validate_every=0), run_dir, progress=False)
    assert not (run_dir / "best.pt").exists() and not (run_dir / "validation.csv").exists()
    assert load_checkpoint(run_dir)["config"]["seed"] == 5  # the run directory's walker is its own


def test_validation_keeps_the_best_walker_and_leaves_the_training_as_it_was(tmp_path):
    cfg = _cfg(total_steps=3072, checkpoint_every=0.0)
    train(cfg, tmp_path / "plain", progress=False)
    train(cfg.replace(validate_every=1024, validate_episodes=3), tmp_path / "val", progress=False)
    # No generator of the run moved: the same episodes and the same last parameters.
    assert _episodes(tmp_path / "plain") == _episodes(tmp_path / "val")
    latest = _params_of(tmp_path / "val" / "checkpoint.pt")
    assert all(torch.equal(v, _params(tmp_path / "plain")[k]) for k, v in latest.items())
    rows = _validations(tmp_path / "val" / "validation.csv")
    assert [r[1] for r in rows] == ["1024", "2048", "3072"]

    averages = [float(r[2]) for r in rows]
    best = int(np.argmax(averages))
    assert [r[3] for r in rows][best] == "1"
    # The run directory now names the best walker; resume still goes on from the latest.
    payload = load_checkpoint(tmp_path / "val")
    assert payload["counters"]["global_step"] == 1024 * (best + 1)
    assert payload["validation"]["best"] == pytest.approx(averages[best], abs=1e-3)
    summary = train(cfg.replace(total_steps=4096), tmp_path / "val", resume=True, progress=False)
    assert summary["global_step"] == 4096
    assert [r[1] for r in _validations(tmp_path / "val" / "validation.csv")][-1] == "4096"


def test_resume_can_extend_a_finished_run(tmp_path):
    cfg = _cfg(total_steps=4096)
    train(cfg, tmp_path / "straight", progress=False)
    train(cfg.replace(total_steps=2048), tmp_path / "split", progress=False)
    train(cfg, tmp_path / "split", resume=True, progress=False)
    a, b = _params(tmp_path / "straight"), _params(tmp_path / "split")
    assert all(torch.equal(a[k], b[k]) for k in a)


def test_resumed_envs_short_of_the_saved_observations_say_so_and_go_on_from_theirs():
    envs = make_vector_env("PlanarBiped-v1", 2, seed=3)
    envs.reset()
    obs, *_ = envs.step(np.zeros((2, 4), np.float32))
    state, said = get_env_state(envs), []
    again, anew = resume_env_episodes(envs, state, obs, said.append)
    assert not anew and said == []
    np.testing.assert_array_equal(again, obs)
    # Saved observations the replay does not reach (a run saved on another machine, say).
    again, anew = resume_env_episodes(envs, state, obs + 1.0, said.append)
    assert not anew and len(said) == 1 and "did not replay to the saved state" in said[0]
    np.testing.assert_array_equal(again, obs)  # the envs' own: the episodes go on from them
    envs.close()


def test_resume_after_a_model_change_keeps_the_agent_and_restarts_the_episodes(tmp_path):
    from agents.checkpoint import save_checkpoint

    cfg = _cfg(total_steps=2048)
    run = tmp_path / "run"
    train(cfg, run, progress=False)
    payload = load_checkpoint(run)
    physics = payload["env_state"]["native"]["task"]["physics"]
    # As a snapshot saved before the motors were tendons: the servos' torque limits instead.
    physics["model"]["actuator_forcerange"] = physics["model"].pop("tendon_frictionloss")
    save_checkpoint(run / "checkpoint.pt", payload)
    said = []
    train(cfg.replace(total_steps=4096), run, resume=True, progress=False, log=said.append)
    assert any("cannot resume their episodes" in line for line in said), said
    resumed = load_checkpoint(run)
    assert resumed["counters"]["global_step"] == 4096
    assert resumed["normalizer"]["count"] == payload["normalizer"]["count"] + 2048
    # The episodes go on from the snapshot's count (their seeds with them), not from 0.
    before = payload["env_state"]["native"]["episodes"]
    after = resumed["env_state"]["native"]["episodes"]
    assert (after >= before + 1).all()


def test_anneal_lr_decays_every_learning_rate_linearly(tmp_path):
    cfg = _cfg(algo="ppo-icm", total_steps=4096, anneal_lr=True)  # 4 updates of 1024
    train(cfg, tmp_path / "run", progress=False)
    payload = load_checkpoint(tmp_path / "run")
    # The last update ran at 1 - 3/4 of each configured rate.
    for opt, lr in (
        ("actor_opt", cfg.actor_lr),
        ("critic_opt", cfg.critic_lr),
        ("icm_opt", cfg.icm_lr),
    ):
        assert payload[opt]["param_groups"][0]["lr"] == pytest.approx(lr / 4), opt


def test_anneal_steps_and_lr_end_shape_the_decay():
    cfg = _cfg(total_steps=8192, anneal_lr=True)  # 8 updates of 1024
    # The default decays over every planned update to 0, as it always has.
    assert [cfg.lr_fraction(u) for u in range(8)] == [1.0 - u / 8 for u in range(8)]
    short = cfg.replace(anneal_steps=4096, lr_end=0.25)  # over 4 updates, then held
    assert [short.lr_fraction(u) for u in (0, 2, 4, 7)] == pytest.approx([1.0, 0.625, 0.25, 0.25])
    assert cfg.replace(anneal_lr=False, lr_end=0.25).lr_fraction(5) == 1.0
    for bad in ({"lr_end": 1.0}, {"lr_end": -0.1}, {"anneal_steps": -1}, {"lr_end": math.nan}):
        with pytest.raises(UsageError, match=next(iter(bad))):
            cfg.replace(**bad).validate()


def test_same_seed_same_result_other_seed_differs(tmp_path):
    train(_cfg(total_steps=2048, seed=3), tmp_path / "a", progress=False)
    train(_cfg(total_steps=2048, seed=3), tmp_path / "b", progress=False)
    train(_cfg(total_steps=2048, seed=4), tmp_path / "c", progress=False)
    a, b, c = (_params(tmp_path / n) for n in "abc")
    assert all(torch.equal(a[k], b[k]) for k in a)
    assert not all(torch.equal(a[k], c[k]) for k in a)
    assert _episodes(tmp_path / "a") == _episodes(tmp_path / "b")


def test_init_from_starts_from_another_runs_networks(tmp_path):
    train(_cfg(total_steps=2048, seed=3), tmp_path / "first", progress=False)
    first = load_checkpoint(tmp_path / "first")
    # A curiosity run on top of a PPO walker: the networks carry over, the rest starts fresh.
    cfg = _cfg(algo="ppo-icm", total_steps=2048, seed=5, init_from=str(tmp_path / "first"))
    with Run.start(cfg, tmp_path / "second", log=lambda _: None) as run:
        state = run.agent.state_dict()
        for part in ("actor", "critic"):
            for k, v in first[part].items():
                assert torch.equal(state[part][k], v), (part, k)
        # ... and its statistics, which have since seen the new envs' first observations.
        assert state["normalizer"]["count"] == first["normalizer"]["count"] + cfg.num_envs
        assert run.global_step == 0 and run.agent.icm is not None
    with pytest.raises(CheckpointError, match="actor_hidden"):
        Run.start(cfg.replace(actor_hidden=(64,)), tmp_path / "third", log=lambda _: None)


def test_truncation_bootstraps_from_final_obs_value():
    # Short time limit, so episodes are cut (truncated) inside the rollout.
    envs = make_vector_env(ENV, 2, seed=0)
    envs.close()
    env_id = "AgentsTestShort-v0"
    if env_id not in gym.registry:
        gym.register(env_id, entry_point=gym.spec(ENV).entry_point, max_episode_steps=5)
    envs = make_vector_env(env_id, 2, seed=0)
    torch.manual_seed(0)
    actor, critic = Actor(24, 4), Critic(24)
    with torch.no_grad():
        actor.log_std.fill_(-5.0)  # small noise: no falls within 5 steps
    norm = RunningNormalizer((24,))
    col = RolloutCollector(envs, actor, critic, norm, torch.Generator().manual_seed(0))
    col.reset()
    buf = RolloutBuffer(8, 2, 24, 4)
    col.collect(buf, 0)
    envs.close()
    assert buf.truncated[4].all() and not buf.terminated.any()
    with torch.no_grad():
        v_final = critic(torch.from_numpy(buf.next_obs[4])).numpy()
    np.testing.assert_allclose(buf.next_values[4], v_final, rtol=1e-6)
    assert not np.allclose(buf.next_values[4], buf.values[5])  # not the reset obs' value
    np.testing.assert_array_equal(buf.next_values[:4], buf.values[1:5])


def _play_by_hand(run_dir, episodes: int) -> tuple[list[float], list[int], list[bool]]:
    """The run's deterministic policy over the test split's first ``episodes``, without
    agents.evaluate: its own normalization, one env per episode, seeded as the vecenv contract
    says (episode g from SeedSequence([test seed, g])). Returns, lengths and falls."""
    payload = load_checkpoint(run_dir)
    cfg = payload["config"]
    actor = Actor(24, 4, cfg["actor_hidden"])
    actor.load_state_dict(payload["actor"])
    norm = payload["normalizer"]
    mean = norm["mean"].numpy()
    std = np.sqrt(norm["m2"].numpy() / norm["count"] + norm["eps"])
    out: tuple[list, list, list] = ([], [], [])
    for g in range(episodes):
        env = gym.make(ENV)
        seed = int(np.random.SeedSequence([SPLIT_SEEDS["test"], g]).generate_state(1)[0])
        obs, _ = env.reset(seed=seed)
        total, steps, done = 0.0, 0, False
        while not done:
            x = np.clip((obs.astype(np.float64) - mean) / std, -norm["clip"], norm["clip"])
            with torch.no_grad():
                mu = actor(torch.from_numpy(x.astype(np.float32)).reshape(1, -1))
            obs, reward, term, trunc, info = env.step(np.clip(mu.numpy()[0], -1.0, 1.0))
            total, steps, done = total + float(reward), steps + 1, term or trunc
        for column, value in zip(out, (total, steps, bool(info["fallen"])), strict=True):
            column.append(value)
        env.close()
    return out


def test_evaluate_prints_table(tmp_path, capsys):
    train(_cfg(total_steps=1024), tmp_path / "run", progress=False)
    rc = main(
        [
            "evaluate",
            str(tmp_path / "run"),
            "--episodes",
            "6",
            "--num-envs",
            "3",
            "--json",
            str(tmp_path / "eval.json"),
        ]
    )
    out = capsys.readouterr().out
    assert rc == 0
    assert "| episodes | max | average | min | std | passing rate | solved |" in out
    assert "| 6 |" in out and "first 100 episodes" in out
    result = json.loads((tmp_path / "eval.json").read_text())
    # Each episode played again here, one env at a time, from the seed the contract gives it.
    returns, lengths, fallen = _play_by_hand(tmp_path / "run", 6)
    assert result["episodes"] == 6
    assert result["returns"] == returns and result["lengths"] == lengths
    assert result["fallen"] == fallen
    assert len(set(returns)) == 6  # distinct episodes: their order is checked too
    assert result["max"] == max(returns) and result["min"] == min(returns)
    assert result["average"] == pytest.approx(statistics.fmean(returns), rel=1e-12)
    assert result["std"] == pytest.approx(statistics.pstdev(returns), rel=1e-9)
    assert result["passing_rate"] == sum(not f for f in fallen) / 6
    row = (
        f"| 6 | {max(returns):.1f} | {statistics.fmean(returns):.1f} | {min(returns):.1f} | "
        f"{statistics.pstdev(returns):.1f} | {sum(not f for f in fallen) / 6:.3f} | no |"
    )
    assert row in out
    # Deterministic policy + per-episode seeds: the number of envs does not change results.
    main(
        [
            "evaluate",
            str(tmp_path / "run"),
            "--episodes",
            "6",
            "--num-envs",
            "2",
            "--json",
            str(tmp_path / "eval2.json"),
        ]
    )
    assert json.loads((tmp_path / "eval2.json").read_text())["returns"] == result["returns"]


@pytest.fixture(scope="module")
def trained_run(tmp_path_factory):
    run = tmp_path_factory.mktemp("trained") / "run"
    train(_cfg(total_steps=1024), run, progress=False)
    return run


def test_missing_and_corrupt_checkpoints(tmp_path, trained_run):
    with pytest.raises(CheckpointError, match="not found"):
        load_checkpoint(tmp_path / "nope.pt")
    with pytest.raises(CheckpointError, match="no checkpoint.pt"):
        load_checkpoint(tmp_path)
    (tmp_path / "garbage.pt").write_bytes(b"not a checkpoint at all")
    with pytest.raises(CheckpointError, match="corrupt"):
        load_checkpoint(tmp_path / "garbage.pt")
    data = (trained_run / "checkpoint.pt").read_bytes()
    (tmp_path / "truncated.pt").write_bytes(data[: len(data) // 2])
    with pytest.raises(CheckpointError, match="corrupt"):
        load_checkpoint(tmp_path / "truncated.pt")
    torch.save({"hello": 1}, tmp_path / "other.pt")
    with pytest.raises(CheckpointError, match="not an agents checkpoint"):
        load_checkpoint(tmp_path / "other.pt")


@pytest.mark.parametrize("generator", ["numpy", "minibatch"])
def test_a_checkpoint_whose_generators_are_spoiled_is_refused_on_resume(
    tmp_path, trained_run, generator
):
    run_dir = tmp_path / "run"
    shutil.copytree(trained_run, run_dir)
    payload = load_checkpoint(run_dir)
    payload["rng"][generator] = ("MT19937", [1, 2], 0) if generator == "numpy" else {"x": 1}
    torch.save(payload, run_dir / "checkpoint.pt")
    with pytest.raises(CheckpointError, match="rng does not restore the generators"):
        resume(run_dir, progress=False)


def test_mismatched_checkpoints(trained_run):
    payload = load_checkpoint(trained_run)
    with pytest.raises(CheckpointError, match="trained on"):
        load_checkpoint(trained_run, env_id="Hopper-v5")
    arch = dict(payload["architecture"], actor_hidden=[64, 64])
    with pytest.raises(CheckpointError, match="another architecture: actor_hidden"):
        load_checkpoint(trained_run, architecture=arch)
    with pytest.raises(CheckpointError, match="does not fit"):
        load_module_state(Actor(24, 4, (64, 64)), payload["actor"], "actor")


def _run_cli(args, capsys):
    try:
        rc = main(args)
    except SystemExit as exc:  # argparse's own usage errors
        rc = exc.code
    err = capsys.readouterr().err
    return rc, err


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["train", "--env", "NoSuchEnv-v0", "--steps", "10"], "unknown environment id"),
        (["train", "--steps", "0"], "must be positive"),
        (["train", "--steps", "ten"], "not an integer"),
        (["train", "--preset", "nope", "--env", ENV], "unknown preset"),
        (["train", "--num-envs", "3", "--env", ENV], "multiple of num_envs"),
        (["train", "--resume", "/no/such/run"], "no run directory"),
        (["evaluate", "/no/such/checkpoint.pt"], "checkpoint not found"),
        (["evaluate", "/no/such/dir/"], "checkpoint not found"),
        (["record", "/no/such/checkpoint.pt"], "checkpoint not found"),
        (["plot", "/no/such/run"], "not a run directory"),
    ],
)
def test_bad_arguments_give_clear_errors(args, message, capsys):
    rc, err = _run_cli(args, capsys)
    assert rc != 0
    assert message in err and "Traceback" not in err


def test_train_refuses_existing_run_and_bad_resume_args(trained_run, capsys):
    rc, err = _run_cli(["train", "--env", ENV, "--out", str(trained_run)], capsys)
    assert rc == 2 and "--resume" in err
    rc, err = _run_cli(["train", "--resume", str(trained_run), "--seed", "5"], capsys)
    assert rc == 2 and "drop --seed" in err
    with pytest.raises(UsageError):
        get_preset("study").replace(minibatch_size=1000).validate()


def test_training_takes_env_kwargs_and_evaluation_the_plain_env(tmp_path, capsys):
    out = tmp_path / "run"
    kwargs = '{"friction_scale_range": [0.7, 1.3], "body_mass_scale_range": [0.9, 1.1]}'
    argv = ["train", "--env", ENV, "--steps", "2048", "--out", str(out), "--no-progress"]
    assert main([*argv, "--env-kwargs", kwargs]) == 0
    config = json.loads((out / "config.json").read_text())
    assert config["env_kwargs"] == json.loads(kwargs)
    with Run(_cfg(env_kwargs=json.loads(kwargs)), tmp_path) as run:  # the envs it trains on
        ranges = set(run.envs.unwrapped.physics._domain.ranges.ranges)
    assert ranges == {("friction_scale", (0.7, 1.3)), ("body_mass_scale", (0.9, 1.1))}
    # A slippery-ground evaluation names its keywords; the plain one has none.
    slippery = '{"friction_scale_range": [0.5, 0.5]}'
    json_out = tmp_path / "slippery.json"
    evaluate_argv = ["evaluate", str(out), "--episodes", "2", "--json", str(json_out)]
    assert main([*evaluate_argv, "--env-kwargs", slippery]) == 0
    assert json.loads(json_out.read_text())["env_kwargs"] == json.loads(slippery)
    assert main(evaluate_argv) == 0
    assert json.loads(json_out.read_text())["env_kwargs"] == {}


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--env-kwargs", "[1, 2]"], "not a JSON object"),
        (["--env-kwargs", '{"friction_scale_range": [2, 1]}'], "friction_scale_range must"),
        (["--env-kwargs", '{"gravity": 3}'], "unexpected keyword argument 'gravity'"),
    ],
)
def test_bad_env_kwargs_are_refused_by_name(flags, message, capsys, tmp_path):
    out = tmp_path / "run"
    try:
        code = main(["train", "--env", ENV, *flags, "--steps", "10", "--out", str(out)])
    except SystemExit as exit_:  # argparse's own type errors
        code = exit_.code
    assert code == 2 and message in capsys.readouterr().err


def test_the_randomized_preset_is_the_solve_preset_on_the_study_ranges():
    from bipedal_mj.domain import STUDY_RANGES

    randomized, solve = get_preset("solve-randomized").validate(), get_preset("solve")
    assert randomized.replace(env_kwargs={}) == solve
    assert {k: tuple(v) for k, v in randomized.env_kwargs.items()} == STUDY_RANGES
    randomized.env_kwargs.clear()  # a preset's copy is the caller's own
    assert get_preset("solve-randomized").env_kwargs


def test_the_quick_preset_is_the_solve_preset_annealed_over_3m_steps_to_a_tenth():
    quick = get_preset("solve-quick").validate()
    assert quick.replace(anneal_steps=0, lr_end=0.0) == get_preset("solve")
    assert quick.lr_fraction(733) == 0.1 and quick.lr_fraction(366) == pytest.approx(0.5505, 1e-3)


def test_evaluation_splits_each_return_into_its_reward_terms():
    from agents.evaluate import evaluate

    result = evaluate("ppo", 6, num_envs=4)  # episodes end on several steps, through autoresets
    terms = result.reward_terms
    assert set(terms) == {"reward_forward", "reward_angle", "reward_ctrl", "reward_fall"}
    np.testing.assert_allclose(sum(np.array(v) for v in terms.values()), result.returns)
    assert result.summary()["reward_terms_mean"]["reward_forward"] > 300


def test_a_preset_picks_its_threads_from_the_machine_and_says_so(monkeypatch, tmp_path):
    from agents.threads import pick_threads

    monkeypatch.setenv("OMP_NUM_THREADS", "3")  # as Ray sets it for a trial of 3 CPUs
    assert pick_threads(0, 0, num_envs=32)[:2] == (3, 3)
    assert pick_threads(0, 0, num_envs=2)[:2] == (2, 3)  # never more env threads than envs
    assert pick_threads(1, 2, num_envs=32)[:2] == (1, 2)  # given numbers are kept
    said = []
    with Run(_cfg(env_threads=0, torch_threads=0), tmp_path, log=said.append) as run:
        assert run.envs.unwrapped.physics.nthread == 3 and torch.get_num_threads() == 3
    torch.set_num_threads(1)  # as the other tests run
    assert said[0] == "3 cores: env threads 3 (picked), torch threads 3 (picked), 1 in rollouts"
    assert json.loads((tmp_path / "config.json").read_text())["env_threads"] == 0


def test_reward_terms_of_envs_that_all_ended_together_come_from_their_final_info():
    from agents.evaluate import step_terms

    done = np.array([True, True])
    info = {"x_position": np.zeros(2), "final_info": {"reward_ctrl": np.array([-1.0, -2.0])}}
    np.testing.assert_array_equal(step_terms(info, ["reward_ctrl"], done), [[-1.0], [-2.0]])


def test_rollouts_and_validation_infer_on_one_torch_thread_and_updates_on_the_runs(
    monkeypatch, tmp_path
):
    # A second torch thread at the rollout's 32-row batches only takes the env threads' core.
    import agents.train as train_module

    seen: dict[str, int] = {}

    def noting(name, fn):
        def wrapper(*args, **kwargs):
            seen[name] = torch.get_num_threads()
            return fn(*args, **kwargs)

        return wrapper

    monkeypatch.setattr(train_module, "ppo_update", noting("update", train_module.ppo_update))
    cfg = _cfg(total_steps=1024, torch_threads=2, validate_every=1024, validate_episodes=2)
    try:
        with Run.start(cfg, tmp_path) as run:
            run.collector.collect = noting("rollout", run.collector.collect)
            run.validation.play = noting("validation", run.validation.play)
            run.step()
            run.validate()
            assert torch.get_num_threads() == 2  # the run's, between the phases
    finally:
        torch.set_num_threads(1)  # as the other tests run
    assert seen == {"rollout": 1, "update": 2, "validation": 1}


def test_using_torch_threads_puts_the_count_back_after_an_error():
    from agents.threads import using_torch_threads

    with pytest.raises(RuntimeError), using_torch_threads(2):
        assert torch.get_num_threads() == 2
        raise RuntimeError("inside")
    assert torch.get_num_threads() == 1


def test_fall_reward_replaces_the_envs_on_falling_steps_for_the_learner_only(monkeypatch, tmp_path):
    import agents.train as train_module

    learned, gae = [], train_module.compute_gae

    def noting_gae(rewards, *args):
        learned.append(np.array(rewards))
        return gae(rewards, *args)

    monkeypatch.setattr(train_module, "compute_gae", noting_gae)
    with Run.start(_cfg(total_steps=1024, fall_reward=-5.0), tmp_path) as run:
        run.step()
        buf = run.buffer
        assert buf.fallen.sum() > 0  # a fresh walker falls within 64 steps in some envs
        assert np.array_equal(learned[0], np.where(buf.fallen, np.float32(-5.0), buf.rewards))
        assert np.array_equal(buf.fallen, buf.rewards == -100.0)  # the env's own, kept
    with open(tmp_path / "episodes.csv", newline="") as f:
        fallen = [float(r["return"]) for r in csv.DictReader(f) if r["fallen"] in ("1", "True")]
    assert fallen and max(fallen) < -90  # logged: the env's returns, its -100 in them


def test_fall_reward_must_be_a_finite_number():
    with pytest.raises(UsageError, match="fall_reward must be a finite number"):
        _cfg(fall_reward=float("nan")).validate()
