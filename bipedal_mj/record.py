"""Records an episode to MP4, offscreen (imageio with its bundled ffmpeg)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np

from bipedal_mj.registration import DEFAULT_ID

Policy = Callable[[np.ndarray], np.ndarray]


def record_video(
    out: str | Path,
    policy: Policy | None = None,
    *,
    env_id: str = DEFAULT_ID,
    seed: int | None = 0,
    max_steps: int | None = None,
    **env_kwargs,
) -> int:
    """Run one episode of ``policy`` (random actions if None) and write it to ``out``.

    Returns the number of frames written: the reset frame plus one per step.
    """
    import imageio.v2 as imageio

    import bipedal_mj  # noqa: F401  (registers the env ids)

    out = Path(out)
    if out.suffix.lower() != ".mp4":
        raise ValueError(f"video path must end in .mp4, got {str(out)!r}")
    if not out.parent.exists():
        raise FileNotFoundError(f"folder {str(out.parent)!r} for the video does not exist")
    env = gym.make(env_id, render_mode="rgb_array", **env_kwargs)
    fps = env.metadata.get("render_fps", 50)
    obs, _ = env.reset(seed=seed)
    if policy is None:
        env.action_space.seed(seed)
        policy = lambda _obs: env.action_space.sample()  # noqa: E731
    frames = 0
    # macro_block_size=1 keeps odd frame sizes as they are instead of resizing with a warning.
    with imageio.get_writer(out, fps=fps, codec="libx264", macro_block_size=1) as writer:
        writer.append_data(env.render())
        frames += 1
        steps = 0
        while max_steps is None or steps < max_steps:
            obs, _, terminated, truncated, _ = env.step(policy(obs))
            writer.append_data(env.render())
            frames += 1
            steps += 1
            if terminated or truncated:
                break
    env.close()
    return frames
