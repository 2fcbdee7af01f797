"""A sweep's results from its trials' run folders: summary table (CSV + Markdown), chart.

Everything is read from each trial's ``episodes.csv`` / ``updates.csv`` (the same files
``agents.plot`` reads), not from Tune's own result files, so the numbers are those of the
runs themselves, also across resumes.  Per trial:

* ``best_avg100``: best mean return over 100 consecutive training episodes (over all
  episodes if the trial has fewer than 100, as ``agents.evaluate`` does);
* ``final_avg100``: mean return of the last 100 episodes;
* ``steps_to_300`` / ``time_to_300_s``: env steps and training seconds (summed over resumes)
  when a 100-episode mean first reached 300, the study's "solved" score; empty if never;
* ``validation_avg`` / ``validation_passing``: where the spec asks for validation episodes,
  the finished run's walker's deterministic average and passing rate on them
  (``validation.json``); for a run that chose its walker on those episodes
  (``validate_every``), the average it was chosen by, which leans high.

Trials that differ only in seed are grouped; with validation episodes a group is ranked by
its worst seed's validation average (or its 20th percentile, or the mean: the spec's
``validation.rank_by``), since a preset is for every seed a user picks; groups with trials
still unvalidated rank after the complete ones.
"""

from __future__ import annotations

import csv
import json
import math
import statistics
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from agents.evaluate import SOLVED_SCORE, SOLVED_WINDOW
from agents.plot import read_columns, smooth
from agents.sweep.spec import SweepSpec

VALIDATION_JSON = "validation.json"
VALIDATION_COLUMNS = ("validation_avg", "validation_passing")
# How a group of seeds is ranked (the spec's validation.rank_by) -> its column.
RANK_COLUMNS = {"worst": "validation_min", "p20": "validation_p20", "mean": "validation_mean"}
TRIAL_COLUMNS_BEFORE = ("trial", "status")
TRIAL_COLUMNS_AFTER = (
    "steps",
    "episodes",
    "best_avg100",
    "final_avg100",
    "steps_to_300",
    "time_to_300_s",
    "train_time_s",
    "run_dir",
)


@dataclass
class TrialRecord:
    """One trial: its searched values, Tune's verdict and its run folder."""

    name: str
    status: str
    """``done``, ``stopped early`` (by the scheduler), ``unfinished`` or ``error``."""
    params: dict[str, Any]
    run_dir: Path
    total_steps: int


def format_value(value: Any) -> str:
    """Short text for a config value (trial names, tables): 4 significant digits."""
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, list | tuple):
        return "x".join(format_value(v) for v in value)
    return str(value)


def cumulative_time(t: np.ndarray) -> np.ndarray:
    """``time_s`` restarts at 0 when a run resumes; add up the pieces."""
    raw = np.asarray(t, np.float64)
    out = raw.copy()
    offset = 0.0
    for i in range(1, len(raw)):
        if raw[i] < raw[i - 1]:  # a new session: its clock started again at 0
            offset += raw[i - 1]
        out[i] = raw[i] + offset
    return out


def run_steps(run_dir: Path) -> int:
    """Env steps a run has logged (last row of its updates.csv), 0 if none."""
    path = Path(run_dir) / "updates.csv"
    ups = read_columns(path) if path.exists() else {}
    return int(ups["global_step"][-1]) if ups else 0


def _window_means(returns: np.ndarray) -> tuple[np.ndarray, int]:
    w = min(SOLVED_WINDOW, len(returns))
    c = np.concatenate([[0.0], np.cumsum(returns)])
    return (c[w:] - c[:-w]) / w, w


def trial_row(rec: TrialRecord, out_dir: Path) -> dict[str, Any]:
    """The summary row of one trial (see the module docstring for the columns)."""
    episodes_csv, updates_csv = rec.run_dir / "episodes.csv", rec.run_dir / "updates.csv"
    eps = read_columns(episodes_csv) if episodes_csv.exists() else {}
    ups = read_columns(updates_csv) if updates_csv.exists() else {}
    row: dict[str, Any] = {"trial": rec.name, "status": rec.status}
    row.update({k: format_value(v) for k, v in rec.params.items()})
    row.update(
        steps=run_steps(rec.run_dir),
        episodes=len(eps["return"]) if eps else 0,
        best_avg100=math.nan,
        final_avg100=math.nan,
        steps_to_300=None,
        time_to_300_s=None,
        train_time_s=float(cumulative_time(ups["time_s"])[-1]) if ups else 0.0,
    )
    try:
        row["run_dir"] = str(rec.run_dir.relative_to(out_dir))
    except ValueError:
        row["run_dir"] = str(rec.run_dir)
    row.update(validation_row(rec.run_dir))
    if eps:
        r = eps["return"]
        means, w = _window_means(r)
        row["best_avg100"] = float(means.max())
        row["final_avg100"] = float(means[-1])
        if w == SOLVED_WINDOW:
            hit = np.flatnonzero(means >= SOLVED_SCORE)
            if hit.size:
                i = int(hit[0]) + w - 1  # the episode completing the first solved window
                row["steps_to_300"] = int(eps["global_step"][i])
                row["time_to_300_s"] = float(cumulative_time(eps["time_s"])[i])
    return row


def validation_row(run_dir: Path) -> dict[str, float]:
    """The run's validation average and passing rate (NaN where it has no validation.json)."""
    path = Path(run_dir) / VALIDATION_JSON
    if not path.exists():
        return dict.fromkeys(VALIDATION_COLUMNS, math.nan)
    data = json.loads(path.read_text())
    return {"validation_avg": data["average"], "validation_passing": data["passing_rate"]}


def validation_stats(averages: Sequence[float]) -> dict[str, Any]:
    """A group's validation averages: how many of its trials have one, their mean, worst,
    20th percentile (linear, numpy's default) and best, and how many of all its trials reached
    300 (a trial without one, unfinished or stopped early, has not)."""
    v = [a for a in averages if not math.isnan(a)]
    counts = {
        "validated": f"{len(v)}/{len(averages)}",
        "validation_300": f"{sum(a >= SOLVED_SCORE for a in v)}/{len(averages)}",
    }
    if not v:
        none = ("validation_mean", "validation_min", "validation_p20", "validation_max")
        return {**counts, **dict.fromkeys(none, math.nan)}
    return {
        **counts,
        "validation_mean": statistics.fmean(v),
        "validation_min": min(v),
        "validation_p20": float(np.percentile(v, 20)),
        "validation_max": max(v),
    }


def group_rows(
    rows: Sequence[dict[str, Any]], search_keys: Sequence[str], validation: bool = False
) -> list[dict[str, Any]]:
    """Trials that differ only in ``seed`` (or are repeats), aggregated: mean/std/min/max of
    ``best_avg100``, how many reached 300 and their median steps to it, and with
    ``validation`` the spread of their validation averages (``validation_stats``).  Empty when
    every group holds one trial."""
    keys = [k for k in search_keys if k != "seed"]
    groups: dict[tuple, list[dict[str, Any]]] = {}
    for row in rows:
        groups.setdefault(tuple(row[k] for k in keys), []).append(row)
    if all(len(g) == 1 for g in groups.values()):
        return []
    out = []
    for values, members in groups.items():
        best = [m["best_avg100"] for m in members if not math.isnan(m["best_avg100"])]
        reached = [m["steps_to_300"] for m in members if m["steps_to_300"] is not None]
        out.append(
            {
                **dict(zip(keys, values, strict=True)),
                "trials": len(members),
                "best_avg100_mean": statistics.fmean(best) if best else math.nan,
                "best_avg100_std": statistics.stdev(best) if len(best) > 1 else math.nan,
                "best_avg100_min": min(best) if best else math.nan,
                "best_avg100_max": max(best) if best else math.nan,
                "reached_300": f"{len(reached)}/{len(members)}",
                "median_steps_to_300": int(statistics.median(reached)) if reached else None,
                **(validation_stats([m["validation_avg"] for m in members]) if validation else {}),
            }
        )
    return out


def sort_rows(rows: Sequence[dict[str, Any]], key: str) -> list[dict[str, Any]]:
    """Best first by ``key``; NaN last. Groups whose trials are not all validated come after
    those that are: their worst seed may be one that has not finished (or was stopped early)."""

    def rank(r: dict[str, Any]) -> tuple:
        done, total = r.get("validated", "1/1").split("/")
        return (done != total, math.isnan(r[key]), -r[key] if not math.isnan(r[key]) else 0)

    return sorted(rows, key=rank)


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.1f}"
    return str(value)


def markdown_table(rows: Sequence[dict[str, Any]], columns: Sequence[str]) -> str:
    """A GitHub-flavoured Markdown table of ``rows`` (floats to one decimal)."""
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(_cell(r.get(c)) for c in columns) + " |" for r in rows]
    return "\n".join(lines)


def write_csv(rows: Sequence[dict[str, Any]], columns: Sequence[str], path: Path) -> Path:
    """Rows as CSV (empty cells for missing values, floats at full precision)."""
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(columns), extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(
                {
                    c: ""
                    if r.get(c) is None or (isinstance(r.get(c), float) and math.isnan(r[c]))
                    else r[c]
                    for c in columns
                }
            )
    return path


def plot_curves(
    records: Sequence[TrialRecord], search_keys: Sequence[str], out: Path, window: int = 100
) -> Path:
    """All trials' learning curves (mean return of the last ``window`` episodes) against env
    steps and training time; trials that differ only in seed share a colour."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = [k for k in search_keys if k != "seed"] or list(search_keys)
    labels = [", ".join(f"{k}={format_value(r.params[k])}" for k in keys) for r in records]
    distinct = list(dict.fromkeys(labels))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, axes = plt.subplots(1, 2, figsize=(14, 5.5), sharey=True)
    curves = []
    for rec, label in zip(records, labels, strict=True):
        path = rec.run_dir / "episodes.csv"
        eps = read_columns(path) if path.exists() else {}
        if eps:
            curves.append((rec, label, eps, cumulative_time(eps["time_s"])))
    longest = max((t[-1] for *_, t in curves), default=0.0)
    unit, scale = ("hours", 3600.0) if longest > 7200 else ("minutes", 60.0)
    if longest <= 120:
        unit, scale = "seconds", 1.0
    shown: set[str] = set()
    for rec, label, eps, t in curves:
        color = colors[distinct.index(label) % len(colors)]
        y = smooth(eps["return"], window)
        kw = {"color": color, "lw": 1.2, "alpha": 0.8}
        if label not in shown:
            kw["label"] = label or rec.name
            shown.add(label)
        axes[0].plot(eps["global_step"], y, **kw)
        kw.pop("label", None)
        axes[1].plot(t / scale, y, **kw)
    for ax, xlabel in zip(axes, ("env steps", f"training time ({unit})"), strict=True):
        ax.axhline(SOLVED_SCORE, color="k", ls="--", lw=0.8)
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(f"mean return of the last {window} episodes")
    if shown:
        axes[0].legend(fontsize="small", loc="best")
    fig.suptitle(f"{len(records)} trials (dashed: {SOLVED_SCORE:.0f}, solved)")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out


@dataclass
class SweepResult:
    """What a sweep left: per-trial records and rows, group rows and the files written."""

    out_dir: Path
    records: list[TrialRecord]
    rows: list[dict[str, Any]]
    groups: list[dict[str, Any]]
    summary_csv: Path
    groups_csv: Path | None
    chart: Path
    table: str
    num_trials: int
    """Trials in the whole sweep (some may not have started yet)."""

    def count(self, status: str) -> int:
        """Trials with this status (``done``, ``stopped early``, ``unfinished``, ``error``)."""
        return sum(r.status == status for r in self.records)

    @property
    def finished(self) -> int:
        """Trials that ran to their end or were stopped by the scheduler."""
        return self.count("done") + self.count("stopped early")

    @property
    def complete(self) -> bool:
        """Every trial of the sweep finished (none unfinished, errored or not started)."""
        return self.finished == self.num_trials


def summarize(
    spec: SweepSpec,
    out_dir: Path,
    records: Sequence[TrialRecord],
    log: Callable[[str], None],
    runs_dir: Path,
) -> SweepResult:
    """Write summary.csv (+ groups.csv) and curves.png for these trials; print the tables."""
    keys = list(spec.search)
    validated = spec.validation is not None
    rows = sort_rows(
        [trial_row(r, out_dir) for r in records],
        "validation_avg" if validated else "best_avg100",
    )
    columns = [*TRIAL_COLUMNS_BEFORE, *keys, *TRIAL_COLUMNS_AFTER]
    if validated:
        columns += VALIDATION_COLUMNS
    summary_csv = write_csv(rows, columns, out_dir / "summary.csv")
    table = markdown_table(rows, columns)
    groups = group_rows(rows, keys, validation=validated)
    groups_csv = None
    if groups:
        rank = RANK_COLUMNS[spec.validation.rank_by] if validated else "best_avg100_mean"
        groups = sort_rows(groups, rank)
        gcols = list(groups[0])
        groups_csv = write_csv(groups, gcols, out_dir / "groups.csv")
        table += "\n\nSame config, other seed (or repeat), aggregated:\n\n" + markdown_table(
            groups, gcols
        )
    chart = plot_curves(records, keys, out_dir / "curves.png")
    log(table)
    log(f"wrote {summary_csv}" + (f", {groups_csv}" if groups_csv else "") + f" and {chart}")
    log(f"TensorBoard of all trials: tensorboard --logdir {runs_dir}")
    return SweepResult(
        out_dir, list(records), rows, groups, summary_csv, groups_csv, chart, table, spec.num_trials
    )
