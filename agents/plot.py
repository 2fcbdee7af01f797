"""`python -m agents plot RUN...`: the study's training figures as one PNG.

Reads each run's ``episodes.csv`` (score per episode) and ``updates.csv`` (per-update means
of entropy, value, value target, advantage, drawn at the episode count reached by that
update), so it needs no TensorBoard parsing.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from agents.errors import UsageError


def read_columns(path: Path) -> dict[str, np.ndarray]:
    """A run log's CSV (``episodes.csv``, ``updates.csv``) as one float array per column
    (empty cells NaN); {} for a file with no rows."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return {}
    return {
        k: np.array([float(r[k]) if r[k] not in ("", "nan") else np.nan for r in rows])
        for k in rows[0]
    }


def smooth(x: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average (shorter window at the start)."""
    c = np.concatenate([[0.0], np.cumsum(x)])
    idx = np.arange(1, len(x) + 1)
    lo = np.maximum(idx - window, 0)
    return (c[idx] - c[lo]) / (idx - lo)


def plot_runs(runs: list[str | Path], out: str | Path, smooth_window: int = 100) -> Path:
    """Draw score (raw + smoothed), entropy, value, value target, advantage, fall rate."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = []
    for run in runs:
        run = Path(run)
        ep_path, up_path = run / "episodes.csv", run / "updates.csv"
        if not ep_path.exists() or not up_path.exists():
            raise UsageError(f"{run} is not a run directory (no episodes.csv / updates.csv)")
        data.append((run.name or str(run), read_columns(ep_path), read_columns(up_path)))
    fig, axes = plt.subplots(3, 2, figsize=(12, 10), sharex=True)
    panels = [
        ("score", None),
        ("fall rate (smoothed)", None),
        ("entropy", "entropy"),
        ("value", "value"),
        ("value target", "value_target"),
        ("advantage", "advantage"),
    ]
    # Up to 10 runs in the default colours, up to 20 in tab20's, then they repeat.
    palette = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    if len(data) > len(palette):
        palette = list(plt.get_cmap("tab20").colors)
    for color, (name, eps, ups) in zip(palette * 10, data, strict=False):
        if eps:
            x = eps["episode"]
            axes[0, 0].plot(x, eps["return"], color=color, alpha=0.25, lw=0.6)
            axes[0, 0].plot(x, smooth(eps["return"], smooth_window), color=color, label=name)
            axes[0, 1].plot(x, smooth(eps["fallen"], smooth_window), color=color, label=name)
        if ups:
            for ax, (_title, key) in zip(axes.flat[2:], panels[2:], strict=True):
                ax.plot(ups["episodes"], ups[key], color=color, label=name)
    for ax, (title, _key) in zip(axes.flat, panels, strict=True):
        ax.set_title(title)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("training episode")
    fig.suptitle(f"training curves (smoothing window {smooth_window} episodes)")
    if len(data) <= 6:
        axes[0, 0].legend(fontsize="small")
        fig.tight_layout()
    else:  # many runs: one legend under the panels rather than over the scores
        handles, labels = axes[0, 0].get_legend_handles_labels()
        rows = math.ceil(len(labels) / 3)
        fig.legend(handles, labels, loc="lower center", ncol=3, fontsize="small")
        fig.tight_layout(rect=(0, min(0.4, 0.025 * rows + 0.01), 1, 1))
    out = Path(out)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
