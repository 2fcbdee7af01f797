"""`python -m agents record`: a headless MP4 of a checkpoint's policy walking."""

from __future__ import annotations

from pathlib import Path

import torch

from agents.errors import UsageError
from agents.evaluate import load_policy


def record(
    path: str | Path,
    out: str | Path,
    *,
    seed: int = 0,
    max_steps: int | None = None,
    stochastic: bool = False,
    env_id: str | None = None,
) -> int:
    """Write a video of the policy with ``bipedal_mj.record.record_video``; returns frames."""
    torch.set_num_threads(1)
    policy, payload = load_policy(path, deterministic=not stochastic, seed=seed)
    try:
        from bipedal_mj.record import record_video
    except ImportError as exc:
        raise UsageError(f"recording needs bipedal_mj.record.record_video ({exc})") from None
    out = Path(out)
    if out.parent and not out.parent.exists():
        raise UsageError(f"output directory does not exist: {out.parent}")
    return int(
        record_video(
            str(out), policy, env_id=env_id or payload["env_id"], seed=seed, max_steps=max_steps
        )
    )
