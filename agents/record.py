"""`python -m agents record`: a headless MP4 of a checkpoint's policy walking."""

from __future__ import annotations

from pathlib import Path

import torch

from agents.errors import UsageError
from agents.evaluate import check_policy_fits, load_policy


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
    out = Path(out)
    if out.suffix.lower() != ".mp4":
        raise UsageError(f"--out: the recorder writes MP4 video, so the path must end in .mp4; "
                         f"got {str(out)!r}")  # fmt: skip
    if out.parent and not out.parent.exists():
        raise UsageError(f"output directory does not exist: {out.parent}")
    policy, payload = load_policy(path, deterministic=not stochastic, seed=seed)
    env_id = env_id or payload["env_id"]
    check_policy_fits(payload, env_id)
    from bipedal_mj.record import record_video

    return int(record_video(str(out), policy, env_id=env_id, seed=seed, max_steps=max_steps))
