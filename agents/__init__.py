"""PPO and PPO+ICM agents (PyTorch) for PlanarBiped-v1 / BipedalWalker-v3.

Modules, one concern each:
    config       -- the single typed Config dataclass and the named presets
    config_flags -- every Config field as a `train` command-line flag
    networks     -- actor (tanh mean + state-independent log sigma), critic, Gaussian helpers
    normalizer   -- Welford running mean/std observation standardization with clipping
    reward_scale -- rewards divided by the running std of the discounted return (optional)
    gae          -- generalized advantage estimation as a pure function
    ppo          -- clipped surrogate / value losses and the K-epoch minibatch update
    icm          -- curiosity: the study's forward model and the full Pathak et al. ICM
    agent        -- what learns (networks, statistics, optimizers) and its state
    vecenv       -- the vector env of a run: PlanarBiped's native one, or a SyncVectorEnv
    rollout      -- preallocated rollout buffer and batched-inference collection
    checkpoint   -- atomic save / validated load (CheckpointError)
    run_log      -- a run's CSV and TensorBoard logs
    train        -- a training run as an object (Run) and the loop that drives it (resume)
    evaluate     -- the study's test table
    validation   -- a run's walker chosen on validation episodes while it trains (best.pt)
    threads      -- the env and torch threads a run picks from the machine
    record       -- a headless MP4 of a policy
    plot         -- the study's training figures as PNG
    sweep        -- Ray Tune sweeps (a package: spec, values, run, summary)
    cli          -- `python -m agents train|evaluate|record|plot|demo|sweep|export`
"""

from agents.config import PRESETS, Config, get_preset

__all__ = ["PRESETS", "Config", "get_preset"]
