"""tools/seed_table.py: a fresh-seed sweep's table, its walkers on the test episodes."""

import json

from agents.config import SPLIT_SEEDS, get_preset
from agents.evaluate import evaluate
from agents.train import train
from tools import seed_table


def test_the_table_plays_each_finished_runs_walker_once_and_lists_the_rest(tmp_path):
    cfg = get_preset("study").replace(
        env_id="PlanarBiped-v1", total_steps=2048, num_envs=2, batch_size=512,
        minibatch_size=256, update_epochs=1, validate_every=1024, validate_episodes=2,
    )  # fmt: skip
    done, under_way = tmp_path / "runs" / "a", tmp_path / "runs" / "b"
    train(cfg.replace(seed=7), done, progress=False)
    train(cfg.replace(seed=8, total_steps=1024), under_way, progress=False)
    (under_way / "config.json").write_text(json.dumps(cfg.replace(seed=8).to_dict()))
    rows = [seed_table.row(run, episodes=3) for run in (done, under_way)]
    assert [r["finished"] for r in rows] == [True, False]
    a = rows[0]
    # The walker is best.pt, the best of the run's validations, played on the test episodes.
    expected = evaluate(done / "best.pt", 3, seed=SPLIT_SEEDS["test"]).summary()["average"]
    assert a["test"] == expected and a["validations"] == 2 and a["steps"] == 2048
    assert json.loads((done / seed_table.TEST_JSON).read_text())["average"] == expected
    cached = (done / seed_table.TEST_JSON).stat().st_mtime_ns
    again = seed_table.row(done, episodes=3)  # read from its cache, not played again
    assert again == a and (done / seed_table.TEST_JSON).stat().st_mtime_ns == cached
    seed_table.keep(done, tmp_path / "kept")
    kept = evaluate(tmp_path / "kept" / "walker.pt", 3, seed=SPLIT_SEEDS["test"]).summary()
    assert kept["average"] == expected  # the exported walker is the run's
    assert (tmp_path / "kept" / seed_table.TEST_JSON).exists()
    text = seed_table.table(rows)
    assert "| 7 |" in text and "| 8 | (training) |" in text
    assert "0 of 1 finished seeds (1 to come) solved" in text
    assert "0 of 1 seeds solved;" in seed_table.table(rows[:1])  # all finished: none to come


def test_seeds_the_spec_plans_without_a_run_are_listed_as_not_started(tmp_path):
    (tmp_path / "spec.json").write_text(json.dumps({"search": {"seed": {"grid": [1, 2, 3]}}}))
    rows = seed_table.unstarted(tmp_path, started={2})
    assert [(r["seed"], r["state"]) for r in rows] == [(1, "not started"), (3, "not started")]
    assert "| 3 | (not started) |" in seed_table.table(rows)
