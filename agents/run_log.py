"""A run's logs: ``episodes.csv``, ``updates.csv``, ``validation.csv`` (where it validates) and
TensorBoard scalars in the run folder."""

from __future__ import annotations

import csv
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from agents.rollout import Episode

EPISODE_FIELDS = [
    "episode",
    "global_step",
    "env_index",
    "return",
    "length",
    "fallen",
    "terminated",
    "time_s",
]
UPDATE_FIELDS = [
    "update",
    "global_step",
    "episodes",
    "time_s",
    "steps_per_second",
    "value",
    "value_target",
    "advantage",
    "entropy",
    "policy_loss",
    "value_loss",
    "approx_kl",
    "clip_fraction",
    "explained_variance",
    "intrinsic_reward",
    "icm_forward_loss",
    "icm_inverse_loss",
]
VALIDATION_CSV = "validation.csv"
# time_s: the run's training clock; seconds: how long the validation took (not in the clock).
VALIDATION_FIELDS = [
    "update", "global_step", "time_s", "average", "passing_rate", "best", "seconds"
]  # fmt: skip
_LOSSES = ("policy_loss", "value_loss", "entropy", "approx_kl", "clip_fraction")


def _truncate_csv(path: Path, key: str, keep_upto: int) -> None:
    """Drop rows logged after the checkpoint we resume from (they will be logged again)."""
    if not path.exists():
        return
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
        fieldnames = rows[0].keys() if rows else None
    if fieldnames is None:
        return
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(fieldnames))
        w.writeheader()
        w.writerows(r for r in rows if int(r[key]) <= keep_upto)


def _open_csv(path: Path, fields: list[str]) -> tuple[Any, csv.DictWriter]:
    new = not path.exists() or path.stat().st_size == 0
    f = open(path, "a", newline="")  # noqa: SIM115 -- closed by RunLog.close
    w = csv.DictWriter(f, fieldnames=fields)
    if new:
        w.writeheader()
    return f, w


class RunLog:
    """Appends to a run folder's logs. On resume, ``resumed_at`` is the checkpoint's episode
    count and global step: what was logged after them is dropped, as the resumed run logs it
    again. Rows go by the global step, which every row has and only ever grows (a TQC run's
    gradient steps stay 0 until ``learning_starts``)."""

    def __init__(self, run_dir: Path, resumed_at: tuple[int, int] | None = None) -> None:
        from torch.utils.tensorboard import SummaryWriter  # slow import, only when training

        purge_step = None
        if resumed_at is not None:
            episodes, purge_step = resumed_at
            _truncate_csv(run_dir / "episodes.csv", "episode", episodes)
            _truncate_csv(run_dir / "updates.csv", "global_step", purge_step)
            _truncate_csv(run_dir / VALIDATION_CSV, "global_step", purge_step)
        self._writer = SummaryWriter(str(run_dir), purge_step=purge_step)
        self._ep_file, self._ep_csv = _open_csv(run_dir / "episodes.csv", EPISODE_FIELDS)
        self._up_file, self._up_csv = _open_csv(run_dir / "updates.csv", UPDATE_FIELDS)
        self._run_dir = run_dir
        self._val_file: Any = None  # opened at the first validation
        self._val_csv: csv.DictWriter | None = None

    def episodes(self, episodes: Iterable[Episode], elapsed: float) -> None:
        for ep in episodes:
            self._ep_csv.writerow(
                {
                    "episode": ep.episode,
                    "global_step": ep.global_step,
                    "env_index": ep.env_index,
                    "return": f"{ep.ret:.6g}",
                    "length": ep.length,
                    "fallen": int(ep.fallen),
                    "terminated": int(ep.terminated),
                    "time_s": f"{elapsed:.2f}",
                }
            )
            self._writer.add_scalar("charts/episodic_return", ep.ret, ep.global_step)
            self._writer.add_scalar("charts/episodic_length", ep.length, ep.global_step)

    def update(self, row: dict[str, Any], curiosity: bool) -> None:
        """One update's ``updates.csv`` row, and its TensorBoard scalars."""
        self._up_csv.writerow(
            {k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()
             if k in UPDATE_FIELDS}
        )  # fmt: skip
        step, add = row["global_step"], self._writer.add_scalar
        for name in ("value", "value_target", "advantage"):
            add(f"values/{name}", row[name], step)
        for name in (*_LOSSES, "explained_variance"):
            add(f"losses/{name}", row[name], step)
        if curiosity:
            add("icm/intrinsic_reward", row["intrinsic_reward"], step)
            for name in ("icm_forward_loss", "icm_inverse_loss"):
                if name in row and row[name] == row[name]:  # NaN: the variant has no such loss
                    add(f"icm/{name[4:]}", row[name], step)
        add("charts/steps_per_second", row["steps_per_second"], step)

    def validation(self, row: dict[str, Any]) -> None:
        """One validation's ``validation.csv`` row (``agents.validation``), and its scalar."""
        if self._val_csv is None:
            self._val_file, self._val_csv = _open_csv(
                self._run_dir / VALIDATION_CSV, VALIDATION_FIELDS
            )
        self._val_csv.writerow(
            {k: f"{v:.6g}" if isinstance(v, float) else v for k, v in row.items()}
        )
        self._val_file.flush()
        self._writer.add_scalar("charts/validation_average", row["average"], row["global_step"])

    def flush(self, tensorboard: bool = False) -> None:
        self._ep_file.flush()
        self._up_file.flush()
        if tensorboard:
            self._writer.flush()

    def close(self) -> None:
        self._ep_file.close()
        self._up_file.close()
        if self._val_file is not None:
            self._val_file.close()
        self._writer.close()
