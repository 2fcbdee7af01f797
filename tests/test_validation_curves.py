"""tools.validation_curves: validation averages side by side, and each setting's first 300."""

from __future__ import annotations

import pytest

from tools.validation_curves import main, median_crossing, setting_of


def _run(root, name, averages, every=250_000):
    run = root / name
    run.mkdir()
    rows = [f"{i},{(i + 1) * every + 1024},1.0,{a},0.9,0,1.0" for i, a in enumerate(averages)]
    header = "update,global_step,time_s,average,passing_rate,best,seconds"
    (run / "validation.csv").write_text("\n".join([header, *rows]) + "\n")
    return run


def test_rows_crossings_and_medians_per_setting(tmp_path, capsys):
    runs = [
        _run(tmp_path, "fast-seed1", [250, 301, 280, 310]),  # crosses at its 2nd validation
        _run(tmp_path, "fast-seed2", [200, 290, 299, 305]),  # at its 4th
        _run(tmp_path, "slow-seed1", [100, 200]),  # never, and stopped at 0.5M
    ]
    out = tmp_path / "table.md"
    main([*map(str, runs), "--at", "500000", "1000000", "--out", str(out)])
    text = capsys.readouterr().out
    assert out.read_text() == text
    rows = {line.split(" | ")[0].strip("| "): line for line in text.splitlines()}
    assert rows["fast-seed1"] == "| fast-seed1 | 1.00M | 301.0 | 310.0 | 0.50M | 310.0 (1.00M) |"
    # Past its last validation a stopped run has no average, not its last one again.
    assert rows["slow-seed1"] == "| slow-seed1 | 0.50M | 200.0 |  | never | 200.0 (0.50M) |"
    assert rows["fast"] == "| fast | 2 | 2 of 2 | 0.75M |"
    assert rows["slow"] == "| slow | 1 | 0 of 1 | later than the budget |"


def test_up_to_reads_each_run_only_that_far(tmp_path, capsys):
    run = _run(tmp_path, "late-seed1", [200, 250, 310])
    main([str(run), "--up-to", "600000"])
    assert "| late | 1 | 0 of 1 |" in capsys.readouterr().out


def test_median_counts_a_seed_that_never_crossed_as_later_than_any():
    assert median_crossing([1_000_000, None, 2_000_000]) == "2.00M"
    assert median_crossing([1_000_000, None]) == "after 1.00M"
    assert median_crossing([None, None, 3_000_000]) == "later than the budget"


def test_a_run_without_validations_is_named(tmp_path):
    (tmp_path / "bare").mkdir()
    with pytest.raises(SystemExit, match="bare: no validation.csv"):
        main([str(tmp_path / "bare")])


def test_a_sweeps_trials_are_grouped_by_sweep_and_their_other_values(tmp_path):
    runs = tmp_path / "solve_fresh_seeds" / "runs"
    assert setting_of(runs / "fcfc8_00000_seed=500") == "solve_fresh_seeds"
    assert setting_of(runs / "a1b2c_00003_gamma=0.99_seed=1") == "solve_fresh_seeds gamma=0.99"
    assert setting_of(tmp_path / "anneal3M-end0.1-seed101") == "anneal3M-end0.1"
