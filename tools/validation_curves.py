"""How soon does a setting's walker reach 300? Runs' validation averages side by side.

For each run directory (``python -m agents train ... --validate-every N``), read its
``validation.csv`` (the deterministic walker's average over the validation episodes at every
``validate_every`` env steps) and print one markdown row: the run, how far it was read, its
average at each of ``--at`` env steps (the validation nearest to it; blank past the run's
last), the first validation at 300 or more, and the best. Runs named ``SETTING-seedS`` are
grouped by setting, a sweep's trials by sweep (and their other searched values); a second
table gives each setting's seeds that got to 300 and the median of their first 300 (a seed
that never got there counts as later than any that did). A first validation 300 is a
crossing, not a solved walker: the test episodes confirm one (``benchmarks/solve_time.py``);
this table only screens settings, on validation episodes.

    python -m tools.validation_curves RUN [RUN ...] [--at 1e6 2e6 3e6] [--up-to 3e6]
        [--out TABLE.md]

``--up-to`` reads each run only to that many env steps, so that runs stopped at different
points compare over the same budget.
"""

from __future__ import annotations

import argparse
import math
import re
import statistics
from collections import defaultdict
from pathlib import Path

from agents.evaluate import SOLVED_SCORE
from agents.plot import read_columns
from agents.run_log import VALIDATION_CSV


def read_validations(run: Path, up_to: float = math.inf) -> list[tuple[int, float]]:
    """(env steps, validation average) of every validation of ``run`` up to ``up_to`` steps."""
    path = run / VALIDATION_CSV
    if not path.is_file():
        raise SystemExit(f"{run}: no validation.csv (was it trained with --validate-every?)")
    cols = read_columns(path)
    if not cols:
        return []
    rows = zip(cols["global_step"].astype(int).tolist(), cols["average"].tolist(), strict=True)
    return [(step, avg) for step, avg in rows if step <= up_to]


def first_crossing(validations: list[tuple[int, float]]) -> int | None:
    """Env steps of the first validation average at or above 300; None if none."""
    return next((step for step, avg in validations if avg >= SOLVED_SCORE), None)


def average_at(validations: list[tuple[int, float]], step: float) -> float | None:
    """The validation average nearest to ``step`` env steps (validations fall on whole
    updates, a little past each multiple of ``validate_every``); None where the run has none
    within half a validation interval, having stopped before it."""
    interval = validations[1][0] - validations[0][0] if len(validations) > 1 else validations[0][0]
    nearest, average = min(validations, key=lambda v: abs(v[0] - step))
    return average if abs(nearest - step) <= interval / 2 else None


# A sweep's trial folder, SWEEP/runs/ID_INDEX_KEY=VALUE..._seed=S (agents.sweep.run.trial_name).
_TRIAL_PREFIX = re.compile(r"^[0-9a-f]{5}_\d{5}_?")
_TRIAL_SEED = re.compile(r"_?seed=\d+")


def setting_of(run: Path) -> str:
    """The run's name without its seed: ``anneal3M-seed101`` -> ``anneal3M``; a sweep's
    trial ``solve_fresh_seeds/runs/fcfc8_00000_seed=500`` -> ``solve_fresh_seeds`` (with
    its other searched values, if any, after the sweep's name)."""
    if _TRIAL_PREFIX.match(run.name) and run.parent.name == "runs":
        rest = _TRIAL_SEED.sub("", _TRIAL_PREFIX.sub("", run.name))
        return run.parent.parent.name + (f" {rest}" if rest else "")
    return re.sub(r"-seed\d+$", "", run.name)


def median_crossing(crossings: list[int | None]) -> str:
    """Median of first crossings, where None (never) sorts after every step."""
    ordered = sorted(crossings, key=lambda c: math.inf if c is None else c)
    middle = [ordered[(len(ordered) - 1) // 2], ordered[len(ordered) // 2]]
    if None in middle:
        return "later than the budget" if middle == [None, None] else f"after {_m(middle[0])}"
    return _m(statistics.mean(middle))


def _m(steps: float | None) -> str:
    return "never" if steps is None else f"{steps / 1e6:.2f}M"


def table(runs: list[Path], at: list[float], up_to: float) -> str:
    head = ["run", "read to", *[f"at {s / 1e6:g}M" for s in at], "first >= 300", "best"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    groups: dict[str, list[int | None]] = defaultdict(list)
    for run in runs:
        vals = read_validations(run, up_to)
        if not vals:
            raise SystemExit(f"{run}: no validation within {up_to:g} env steps")
        crossing = first_crossing(vals)
        groups[setting_of(run)].append(crossing)
        cells = [average_at(vals, s) for s in at]
        best_step, best = max(vals, key=lambda v: v[1])
        lines.append(
            f"| {run.name} | {_m(vals[-1][0])} | "
            + " | ".join("" if c is None else f"{c:.1f}" for c in cells)
            + f" | {_m(crossing)} | {best:.1f} ({_m(best_step)}) |"
        )
    lines.append("")
    lines.append("| setting | seeds | reached 300 | median first >= 300 |")
    lines.append("|---|---|---|---|")
    for name, crossings in groups.items():
        reached = sum(c is not None for c in crossings)
        lines.append(
            f"| {name} | {len(crossings)} | {reached} of {len(crossings)} "
            f"| {median_crossing(crossings)} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", type=Path)
    p.add_argument("--at", nargs="+", type=float, default=[1e6, 2e6, 3e6], help="env steps")
    p.add_argument("--up-to", type=float, default=math.inf, help="env steps read per run")
    p.add_argument("--out", type=Path, help="also write the table here")
    args = p.parse_args(argv)
    text = table(args.runs, args.at, args.up_to)
    print(text, end="")
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)


if __name__ == "__main__":
    main()
