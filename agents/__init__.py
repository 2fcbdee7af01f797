"""PPO and PPO+ICM agents (PyTorch) for PlanarBiped-v0 / BipedalWalker-v3.

Modules, one concern each:
    config      -- the single typed Config dataclass and the named presets
    networks    -- actor (tanh mean + state-independent log sigma), critic, Gaussian helpers
    normalizer  -- Welford running mean/std observation standardization with clipping
    gae         -- generalized advantage estimation as a pure function
    ppo         -- clipped surrogate / value losses and the K-epoch minibatch update
    icm         -- curiosity: the study's forward model and the full Pathak et al. ICM
    vecenv      -- the one factory that builds the vector env (swap point for a native one)
    rollout     -- preallocated rollout buffer and batched-inference collection
    checkpoint  -- atomic save / validated load (CheckpointError)
    train       -- the training loop (TensorBoard, CSV logs, progress bar, resume)
    evaluate    -- the study's test table
    plot        -- the study's training figures as PNG
    cli         -- `python -m agents train|evaluate|record|plot|demo`
"""

from agents.config import PRESETS, Config, get_preset

__all__ = ["PRESETS", "Config", "get_preset"]
