"""Shipped policies: exported from a run, found by name, and (when shipped) walking."""

import pytest

from agents import checkpoint
from agents.cli import main
from agents.evaluate import load_policy


@pytest.fixture()
def pretrained_dir(tmp_path, monkeypatch):
    monkeypatch.setattr(checkpoint, "PRETRAINED_DIR", tmp_path / "pretrained")
    return tmp_path / "pretrained"


@pytest.fixture()
def short_run(tmp_path):
    run = tmp_path / "run"
    args = ["train", "--steps", "2048", "--num-envs", "4", "--out", str(run), "--no-progress"]
    assert main(args) == 0
    return run


def test_export_ships_a_small_policy_found_by_name(short_run, pretrained_dir, capsys):
    run = short_run
    assert main(["export", str(run), "--name", "tiny"]) == 0
    shipped = pretrained_dir / "tiny.pt"
    assert shipped.exists() and shipped.stat().st_size < (run / "checkpoint.pt").stat().st_size
    policy, payload = load_policy("tiny")
    assert payload["env_id"] == "PlanarBiped-v0" and "actor_opt" not in payload
    assert main(["evaluate", "tiny", "--episodes", "2", "--num-envs", "2"]) == 0
    assert "| 2 |" in capsys.readouterr().out


def test_unknown_name_lists_the_shipped_ones(pretrained_dir, capsys):
    pretrained_dir.mkdir()
    assert main(["evaluate", "no-such-policy"]) != 0
    assert "shipped policies" in capsys.readouterr().err


def test_export_rejects_odd_names(tmp_path, pretrained_dir, capsys):
    assert main(["export", str(tmp_path), "--name", "../escape"]) != 0
    assert "names are" in capsys.readouterr().err


@pytest.mark.parametrize("name", checkpoint.pretrained_names())
def test_shipped_policies_walk(name):
    from agents.evaluate import evaluate

    # A short look; the README's 1000-episode tables are the real measure.
    result = evaluate(name, episodes=10, num_envs=10)
    assert sum(result.fallen) <= 3 and sum(result.returns) / len(result.returns) > 150


def test_demo_shows_the_shipped_walker_then_trains_a_new_one(
    tmp_path, short_run, pretrained_dir, capsys
):
    assert main(["export", str(short_run), "--name", "ppo"]) == 0
    out = tmp_path / "demo"
    demo = ["demo", "--steps", "4096", "--episodes", "2", "--out", str(out), "--preset", "fast"]
    assert main(demo) == 0
    printed = capsys.readouterr().out
    assert "shipped policy ppo" in printed and printed.count("| 2 |") == 2
    assert (out / "ppo_shipped.mp4").stat().st_size > 0 and (out / "walk.mp4").stat().st_size > 0
