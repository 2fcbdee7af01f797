"""Does a preset solve on every seed? The table of a sweep over fresh seeds, on the test episodes.

For each finished trial of the sweep in ``SWEEP_DIR`` (``python -m agents sweep``): its seed,
training time, the validation average of its walker (the best of its validations, from
``validation.csv``, and when it was reached), and that walker (what ``agents evaluate RUN``
plays: ``best.pt``) on ``--episodes`` deterministic test episodes, with its passing rate and
whether it solved (its first 100 average 300). The test episodes choose nothing here: every
walker was chosen by its run on validation episodes before this plays them. Each evaluation is
cached as ``RUN/test.eval.json``, so a table of a sweep still under way fills in as trials
finish (unfinished trials are listed, not played).

    python -m tools.seed_table runs/sweeps/solve_fresh_seeds [--episodes 100] [--out TABLE.md]
        [--keep DIR]

``--keep DIR`` copies each finished run's logs, validations and test table into
``DIR/runs/TRIAL/``, with its walker exported alone (``walker.pt``: no optimizer or env
state, what ``agents evaluate`` plays), small enough to commit.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import shutil
import statistics
from pathlib import Path

from agents.checkpoint import BEST_NAME, CHECKPOINT_NAME, export_policy
from agents.config import SPLIT_SEEDS
from agents.errors import UsageError
from agents.evaluate import SOLVED_SCORE, evaluate
from agents.plot import read_columns
from agents.run_log import VALIDATION_CSV
from agents.sweep.summary import cumulative_time

TEST_JSON = "test.eval.json"


def finished(run: Path) -> bool:
    """The run trained its planned steps (and so played its last validation)."""
    config = json.loads((run / "config.json").read_text())
    if not config.get("validate_every"):
        raise UsageError(f"{run} does not choose its walker on validation (validate_every = 0)")
    ups = read_columns(run / "updates.csv") if (run / "updates.csv").exists() else {}
    batch = config["batch_size"]
    planned = -(-config["total_steps"] // batch) * batch
    return bool(ups) and int(ups["global_step"][-1]) >= planned and (run / BEST_NAME).exists()


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def row(run: Path, episodes: int) -> dict:
    """One trial's row; plays (or reads the cached) test episodes of a finished run."""
    config = json.loads((run / "config.json").read_text())
    out = {"seed": config["seed"], "run": run.name, "finished": finished(run)}
    if not out["finished"]:
        return out
    ups = read_columns(run / "updates.csv")
    out["minutes"] = float(cumulative_time(ups["time_s"])[-1]) / 60
    out["steps"] = int(ups["global_step"][-1])
    with open(run / VALIDATION_CSV, newline="") as f:
        vals = list(csv.DictReader(f))
    best = [r for r in vals if r["best"] == "1"][-1]  # the run's own choice, best.pt
    out["validation"] = float(best["average"])
    out["best_step"] = int(best["global_step"])
    out["validations_300"] = sum(float(r["average"]) >= SOLVED_SCORE for r in vals)
    out["validations"] = len(vals)
    # Runs from before the clock left the validations out (their validation.csv has no seconds).
    out["clock_with_validations"] = "seconds" not in vals[0]
    cached, walker = run / TEST_JSON, digest(run / BEST_NAME)
    test = json.loads(cached.read_text()) if cached.exists() else None
    if test is None or test.get("walker_sha256") != walker or test["episodes"] != episodes:
        partial = run / f"{TEST_JSON}.partial"  # played again for another walker or count
        evaluate(run, episodes, seed=SPLIT_SEEDS["test"], json_out=partial)
        test = {**json.loads(partial.read_text()), "walker_sha256": walker}
        cached.write_text(json.dumps(test, indent=1) + "\n")
        partial.unlink()
    out.update(test=test["average"], passing=test["passing_rate"], solved=test["solved"])
    return out


KEPT_FILES = ("config.json", "episodes.csv", "updates.csv", "validation.csv", TEST_JSON)


def keep(run: Path, dst: Path) -> None:
    """A finished run's logs and exported walker in ``dst``."""
    dst.mkdir(parents=True, exist_ok=True)
    for name in KEPT_FILES:
        shutil.copy2(run / name, dst / name)
    export_policy(run, dst / "walker.pt")  # a run directory names its walker: best.pt


def unstarted(sweep_dir: Path, started: set[int]) -> list[dict]:
    """Rows for the seeds the sweep's spec will run that have no run yet."""
    spec = sweep_dir / "spec.json"
    planned = json.loads(spec.read_text())["search"].get("seed", {}) if spec.exists() else {}
    seeds = planned.get("grid", [])
    return [
        {"seed": s, "finished": False, "state": "not started"} for s in seeds if s not in started
    ]


def table(rows: list[dict]) -> str:
    lines = [
        "| seed | training time | walker: best validation average (at steps; validations >= 300) "
        "| test episodes: average | passing | solved |",
        "|---|---|---|---|---|---|",
    ]
    for r in sorted(rows, key=lambda r: r["seed"]):
        if not r["finished"]:
            lines.append(f"| {r['seed']} | ({r.get('state', 'training')}) | | | | |")
            continue
        lines.append(
            f"| {r['seed']} | {r['minutes']:.1f} min ({r['steps'] / 1e6:.1f}M steps"
            f"{', with its validations' if r['clock_with_validations'] else ''}) | "
            f"{r['validation']:.1f} ({r['best_step'] / 1e6:.2f}M; {r['validations_300']} of "
            f"{r['validations']}) | {r['test']:.1f} | {r['passing']:.2f} | "
            f"{'yes' if r['solved'] else 'no'} |"
        )
    done = [r for r in rows if r["finished"]]
    if done:
        tests = [r["test"] for r in done]
        to_come = len(rows) - len(done)
        counted = f"finished seeds ({to_come} to come)" if to_come else "seeds"
        spread = f" ± {statistics.stdev(tests):.1f}" if len(tests) > 1 else ""
        lines += [
            "",
            f"{sum(r['solved'] for r in done)} of {len(done)} {counted} solved; "
            f"test average {statistics.fmean(tests):.1f}"
            f"{spread} (mean ± sample standard deviation), median {statistics.median(tests):.1f}, "
            f"worst {min(tests):.1f}",
        ]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep_dir", type=Path)
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--out", type=Path, help="also write the table here")
    parser.add_argument("--keep", type=Path, help="copy the finished runs' logs and walkers here")
    args = parser.parse_args()
    runs = sorted(p for p in (args.sweep_dir / "runs").glob("*") if (p / CHECKPOINT_NAME).exists())
    if not runs:
        raise SystemExit(f"no runs with a checkpoint in {args.sweep_dir / 'runs'}")
    rows = [row(run, args.episodes) for run in runs]
    for run, r in zip(runs, rows, strict=True):
        if args.keep is not None and r["finished"]:
            keep(run, args.keep / "runs" / run.name)
    text = table(rows + unstarted(args.sweep_dir, {r["seed"] for r in rows}))
    print(text)
    if args.out is not None:
        args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()
