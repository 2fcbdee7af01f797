"""Sweeps on Ray Tune: spec validation, summary numbers, and a tiny sweep on a local Ray.

The Ray test is skipped (with the reason) when Ray Tune is not installed; CI installs the
``sweep`` extra so that it runs there.
"""

import csv
import hashlib
import json
import math
import os
import signal
import sys
from pathlib import Path

import numpy as np
import pytest

from agents.cli import main
from agents.config import SPLIT_SEEDS
from agents.errors import UsageError
from agents.run_log import EPISODE_FIELDS
from agents.sweep.run import trial_config
from agents.sweep.spec import parse_spec
from agents.sweep.summary import (
    VALIDATION_JSON,
    TrialRecord,
    cumulative_time,
    format_value,
    sort_rows,
    summarize,
    trial_row,
    validation_stats,
)

SWEEPS = Path(__file__).resolve().parent.parent / "sweeps"
RAY_REASON = 'Ray Tune is not installed (pip install -e ".[sweep]")'
YAML_REASON = 'PyYAML is not installed (pip install -e ".[sweep]")'
TINY_BASE = {
    "preset": "study",
    "total_steps": 4096,
    "num_envs": 2,  # 2048 steps per env: every env ends at least one episode (1600 max)
    "batch_size": 512,
    "minibatch_size": 256,
    "update_epochs": 2,
    "checkpoint_every": 0,  # after every update: an interrupted trial resumes from one
}


def _tiny_spec(**changes):
    raw = {
        "name": "tiny",
        "base": dict(TINY_BASE),
        "search": {"seed": {"grid": [0, 1]}},
        "resources": {"cpus_per_trial": 1, "max_concurrent": 1},
    }
    raw.update(changes)
    return parse_spec(raw)


# --- spec validation (no Ray needed) ---------------------------------------------------------


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        (
            {"search": {"gama": {"grid": [0.9]}}},
            "unknown Config field 'gama' (did you mean 'gamma'?)",
        ),
        ({"base": {"lr": 1e-4}}, "unknown Config field 'lr'"),
        ({"search": {"gamma": {"grid": [0.9, 1.5]}}}, "gamma=1.5: gamma must be in (0, 1]"),
        ({"search": {"gamma": {"grdi": [0.9]}}}, "unknown search 'grdi' (did you mean 'grid'?)"),
        ({"search": {"gamma": {"uniform": [0.99, 0.9]}}}, "low must be < high"),
        ({"search": {"actor_lr": {"loguniform": [0.0, 1e-3]}}}, "must be > 0"),
        ({"search": {"seed": {"uniform": [0, 10]}}}, "uniform needs a float field"),
        ({"search": {"seed": [0, 1]}}, "give exactly one of grid, choice"),
        ({"search": {"seed": {"grid": []}}}, "expected a non-empty list"),
        ({"search": {"seed": {"grid": [0, "one"]}}}, "search.seed.grid[1]: expected an integer"),
        ({"search": {"algo": {"choice": ["ppo", "a2c"]}}}, "unknown algo 'a2c'"),
        ({"search": {"actor_hidden": {"grid": [[64, 0]]}}}, "must be >= 1, got 0"),
        ({"search": {"normalize_obs": {"grid": [1, 0]}}}, "expected true or false"),
        ({"base": {**TINY_BASE, "batch_size": 511}}, "batch_size (511) must be a multiple"),
        ({"base": {"preset": "slow"}}, "unknown preset 'slow'"),
        ({"base": {"env_id": "NoSuchEnv-v0"}}, "unknown environment id 'NoSuchEnv-v0'"),
        ({"base": {"gamma": {"grid": [0.9]}}}, "base fields take one value"),
        ({"base": {"actor_lr": -1e-4}}, "learning rate must be > 0"),
        ({"base": {"total_steps": 4096.5}}, "base.total_steps: expected an integer"),
        ({"num_samples": 0}, "num_samples: must be >= 1"),
        ({"resources": {"cpus": 2}}, "unknown key 'cpus'"),
        ({"base": {**TINY_BASE, "torch_threads": 2}}, "would over-subscribe the cores"),
        ({"scheduler": "hyperband"}, "expected one of asha, median"),
        ({"scheduler": {"type": "asha", "metric": "retrun"}}, "'retrun' is not reported"),
        ({"scheduler": {"type": "asha", "grace_period": 4096}}, "must be below the trials'"),
        ({"scheduler": {"type": "median", "reduction_factor": 2}}, "unknown key"),
        ({"seeds": [0, 1]}, "unknown key 'seeds'"),
        ({"validation": 100}, "validation: expected a mapping"),
        ({"validation": {"episodes": 0}}, "validation.episodes: must be >= 1"),
        ({"validation": {"rank_by": "wrost"}}, "'wrost' (did you mean 'worst'?)"),
        ({"validation": {"seeds": 3}}, "unknown key 'seeds'"),
    ],
)
def test_bad_spec_gives_a_clear_error(changes, message):
    with pytest.raises(UsageError) as exc:
        _tiny_spec(**changes)
    assert message in str(exc.value)


def test_spec_values_and_trial_configs():
    spec = _tiny_spec(
        search={
            "seed": {"grid": [0, 1, 2]},
            "gamma": {"choice": [0.9, 0.99]},
            "actor_hidden": {"grid": [[64, 64], [256, 128]]},
            "actor_lr": {"loguniform": [1e-5, 1e-3]},
        },
        num_samples=2,
        scheduler="asha",
    )
    assert spec.num_trials == 2 * 3 * 2
    assert spec.max_total_steps == 4096
    assert spec.scheduler.grace_period == 409 and spec.scheduler.metric == "return_mean_100"
    cfg = trial_config(spec.base.to_dict(), {"seed": 2, "gamma": 0.99, "actor_hidden": [64, 64]})
    assert (cfg.seed, cfg.gamma, cfg.actor_hidden, cfg.num_envs) == (2, 0.99, (64, 64), 2)
    assert json.loads(json.dumps(spec.to_dict())) == spec.to_dict()


def test_cli_bad_spec_file_fails_before_anything_starts(tmp_path, capsys):
    pytest.importorskip("yaml", reason=YAML_REASON)
    bad = tmp_path / "bad.yaml"
    bad.write_text("base: {total_steps: 4096}\nsearch:\n  gama: {grid: [0.9, 0.99]}\n")
    out = tmp_path / "out"
    assert main(["sweep", str(bad), "--out", str(out)]) == 2
    assert "error: spec search: unknown Config field 'gama'" in capsys.readouterr().err
    assert not out.exists()
    bad.write_text("search: {gamma: {grid: [0.9, 0.99]\n")
    assert main(["sweep", str(bad), "--out", str(out)]) == 2
    assert "is not valid YAML" in capsys.readouterr().err


def test_yaml_reads_exponent_floats(tmp_path):
    pytest.importorskip("yaml", reason=YAML_REASON)
    from agents.sweep.spec import load_spec

    path = tmp_path / "s.yaml"
    path.write_text("base: {actor_lr: 3e-4, total_steps: 5e6}\n")
    spec = load_spec(path)
    assert spec.base.actor_lr == 3e-4 and spec.base.total_steps == 5_000_000
    assert spec.name == "s"


@pytest.mark.parametrize("path", sorted(SWEEPS.glob("*.yaml")), ids=lambda p: p.name)
def test_example_specs_are_valid(path):
    pytest.importorskip("yaml", reason=YAML_REASON)
    from agents.sweep.spec import load_spec

    spec = load_spec(path)
    assert spec.name == path.stem and spec.num_trials >= 2


def test_without_ray_the_command_says_how_to_install(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` now raises ImportError
    out = tmp_path / "out"
    assert main(["sweep", str(SWEEPS / "smoke.yaml"), "--out", str(out)]) == 2
    assert 'pip install -e ".[sweep]"' in capsys.readouterr().err
    assert not out.exists()


# --- summary numbers (no Ray needed) ---------------------------------------------------------


def test_summary_row_best_window_and_time_to_300(tmp_path):
    run = tmp_path / "runs" / "t0"
    run.mkdir(parents=True)
    returns = np.concatenate([np.full(100, 0.0), np.full(150, 400.0)])
    # The run was resumed after episode 120: its clock restarted at 0.
    t = np.where(np.arange(250) < 120, np.arange(250) * 1.0, (np.arange(250) - 120) * 1.0 + 0.5)
    with open(run / "episodes.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=EPISODE_FIELDS)
        w.writeheader()
        for i, (r, ti) in enumerate(zip(returns, t, strict=True)):
            w.writerow(
                {
                    "episode": i,
                    "global_step": 100 * (i + 1),
                    "env_index": 0,
                    "return": r,
                    "length": 100,
                    "fallen": 0,
                    "terminated": 0,
                    "time_s": ti,
                }
            )
    (run / "updates.csv").write_text("update,global_step,time_s\n1,12500,60.0\n2,25000,70.0\n")
    row = trial_row(TrialRecord("t0", "done", {"seed": 0}, run, 25000), tmp_path)
    assert row["best_avg100"] == 400.0 and row["final_avg100"] == 400.0
    # First 100-episode window with mean >= 300: episodes 75..174, completed by episode 174.
    assert row["steps_to_300"] == 100 * 175
    assert row["time_to_300_s"] == pytest.approx(119.0 + (174 - 120) + 0.5)
    assert (row["steps"], row["episodes"], row["run_dir"]) == (25000, 250, "runs/t0")
    assert list(cumulative_time([0.0, 5.0, 1.0, 2.0, 0.5])) == [0.0, 5.0, 6.0, 7.0, 7.5]


def test_seeds_of_a_setting_are_ranked_by_their_worst_validation_average(tmp_path):
    # Setting A: a better mean from one lucky seed; setting B: every seed near 300.
    validation = {("A", 0): 330.0, ("A", 1): 250.0, ("A", 2): 335.0,
                  ("B", 0): 299.0, ("B", 1): 301.0, ("B", 2): 303.0}  # fmt: skip
    records = []
    for (setting, seed), average in validation.items():
        run = tmp_path / "runs" / f"{setting}{seed}"
        run.mkdir(parents=True)
        (run / VALIDATION_JSON).write_text(json.dumps({"average": average, "passing_rate": 1.0}))
        params = {"ent_coef": 0.0 if setting == "A" else 0.01, "seed": seed}
        records.append(TrialRecord(f"{setting}{seed}", "done", params, run, 4096))
    run = tmp_path / "runs" / "unvalidated"
    run.mkdir()
    records.append(TrialRecord("C0", "stopped early", {"ent_coef": 0.1, "seed": 0}, run, 4096))
    search = {"ent_coef": {"grid": [0.0, 0.01, 0.1]}, "seed": {"grid": [0, 1, 2]}}
    for rank_by, first in (("worst", 0.01), ("p20", 0.01), ("mean", 0.0)):
        spec = _tiny_spec(search=search, validation={"rank_by": rank_by})
        result = summarize(spec, tmp_path, records, log=lambda _: None, runs_dir=tmp_path)
        assert [g["ent_coef"] for g in result.groups][:2] == [
            format_value(first),
            format_value(0.01 if first == 0.0 else 0.0),
        ], rank_by
    a = next(g for g in result.groups if g["ent_coef"] == "0")
    assert (a["validation_min"], a["validation_max"], a["validation_300"]) == (250.0, 335.0, "2/3")
    assert a["validation_p20"] == pytest.approx(282.0)  # 250 + 0.4 * (330 - 250)
    assert a["validation_mean"] == pytest.approx(305.0)
    assert a["validated"] == "3/3"
    c = next(g for g in result.groups if g["ent_coef"] == "0.1")
    assert math.isnan(c["validation_min"]) and c["validation_300"] == "0/1"
    assert result.groups[-1] is c  # a setting without validation ranks last
    assert math.isnan(next(r for r in result.rows if r["trial"] == "C0")["validation_avg"])


def test_a_group_with_a_trial_still_unvalidated_ranks_after_the_complete_ones():
    complete = {"validated": "2/2", "validation_min": 290.0}
    partial = {"validated": "1/2", "validation_min": 310.0}  # its other seed may be its worst
    assert sort_rows([partial, complete], "validation_min") == [complete, partial]
    stats = validation_stats([305.0, math.nan])
    assert (stats["validated"], stats["validation_300"], stats["validation_min"]) == (
        "1/2",
        "1/2",
        305.0,
    )


# --- a tiny sweep on a local Ray -------------------------------------------------------------


def _digests(run_dir: Path) -> dict[str, str]:
    return {
        p.name: hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(run_dir.iterdir())
        if p.is_file()
    }


@pytest.fixture
def ray_tmp(tmp_path_factory, monkeypatch):
    """Ray's session files under pytest's temp folder, at a path short enough for its unix
    sockets (107 bytes); no Ray left running afterwards."""
    ray = pytest.importorskip("ray", reason=RAY_REASON)
    pytest.importorskip("ray.tune", reason=RAY_REASON)
    pytest.importorskip("yaml", reason=YAML_REASON)
    monkeypatch.setenv("RAY_TMPDIR", str(tmp_path_factory.mktemp("ray")))
    monkeypatch.setenv("RAY_DEDUP_LOGS", "0")
    yield ray
    ray.shutdown()


def _interrupt_after_first_trial(marker: Path):
    """A Tune callback that sends this process SIGUSR1 (Tune's own "stop the experiment,
    save its state" signal, as Ctrl+C) once the first trial has finished; once only, also
    across the restore that unpickles it again."""
    from ray import tune

    class Interrupt(tune.Callback):
        def on_trial_complete(self, iteration, trials, trial, **info):
            if not marker.exists():
                marker.touch()
                os.kill(os.getpid(), signal.SIGUSR1)

    return Interrupt()


def test_tiny_sweep_on_local_ray_resumes_without_rerunning_finished_trials(
    ray_tmp, tmp_path, capsys
):
    from agents.sweep.run import run_sweep

    out = tmp_path / "sweep"
    # 2 trials (seeds 0, 1), one at a time, each walker then playing 3 validation episodes.
    spec = _tiny_spec(validation={"episodes": 3})

    # 1. Interrupted after the first trial: one done, the other unfinished or not started.
    first = run_sweep(
        spec,
        out,
        num_cpus=2,
        verbose=0,
        callbacks=[_interrupt_after_first_trial(tmp_path / "interrupted")],
    )
    assert not ray_tmp.is_initialized()  # the sweep started its own local Ray, and stopped it
    assert first.count("done") == 1 and not first.complete, first.table
    assert len(first.records) == 1 + first.count("unfinished")
    (done,) = [r for r in first.records if r.status == "done"]
    before = _digests(done.run_dir)
    assert {"config.json", "checkpoint.pt", "episodes.csv", "updates.csv"} <= set(before)

    # 2. Same command again: Tune restores the sweep; only the unfinished trial runs.
    second = run_sweep(spec, out, num_cpus=2, verbose=0)
    assert second.count("done") == 2 and second.complete, second.table
    assert _digests(done.run_dir) == before  # the finished trial was not rerun
    for rec in second.records:
        names = {p.name for p in rec.run_dir.iterdir()}
        assert {"config.json", "checkpoint.pt", "episodes.csv", "updates.csv"} <= names
        assert any(n.startswith("events.out.tfevents") for n in names)
        cfg = json.loads((rec.run_dir / "config.json").read_text())
        assert (cfg["seed"], cfg["num_envs"], cfg["total_steps"]) == (rec.params["seed"], 2, 4096)
        with open(rec.run_dir / "updates.csv", newline="") as f:  # each update logged once
            assert [int(r["update"]) for r in csv.DictReader(f)] == list(range(1, 9))
        with open(rec.run_dir / "episodes.csv", newline="") as f:
            episodes = [int(r["episode"]) for r in csv.DictReader(f)]
        assert len(episodes) == len(set(episodes)) >= 2
    with open(out / "summary.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert sorted(r["seed"] for r in rows) == ["0", "1"]
    for r in rows:
        assert r["status"] == "done" and r["steps"] == "4096"
        assert int(r["episodes"]) >= 2 and np.isfinite(float(r["best_avg100"]))
        assert r["steps_to_300"] == ""  # 4096 steps do not teach the walker to walk
        assert float(r["validation_avg"]) < 0  # ... so it falls in its validation episodes
    for rec in second.records:
        played = json.loads((rec.run_dir / VALIDATION_JSON).read_text())
        assert (played["episodes"], played["seed"]) == (3, SPLIT_SEEDS["validation"])
    with open(out / "groups.csv", newline="") as f:
        (group,) = list(csv.DictReader(f))
    assert group["validation_300"] == "0/2" and float(group["validation_min"]) < 0
    assert (out / "groups.csv").exists() and (out / "curves.png").stat().st_size > 10_000
    assert "| trial | status | seed |" in capsys.readouterr().out

    # 3. A finished sweep resumed through the CLI: nothing reruns, the table comes again.
    snapshot = {r.name: _digests(r.run_dir) for r in second.records}
    spec_file = tmp_path / "tiny.yaml"
    spec_file.write_text(
        json.dumps(  # JSON is YAML: the same spec, as a file
            {
                "name": "tiny",
                "base": TINY_BASE,
                "search": {"seed": {"grid": [0, 1]}},
                "resources": {"cpus_per_trial": 1, "max_concurrent": 1},
                "validation": {"episodes": 3},
            }
        )
    )
    assert main(["sweep", str(spec_file), "--out", str(out), "--verbose", "0"]) == 0
    assert {r.name: _digests(r.run_dir) for r in second.records} == snapshot
    printed = capsys.readouterr().out
    assert "resuming the sweep" in printed and printed.count("| done |") == 2

    # A different spec is refused for this folder (Tune cannot change a search space).
    other = tmp_path / "other.yaml"
    other.write_text(json.dumps({"name": "tiny", "base": TINY_BASE}))
    assert main(["sweep", str(other), "--out", str(out)]) == 2
    assert "holds a sweep from another spec" in capsys.readouterr().err
