"""The one configuration dataclass and the named presets.

Every hyperparameter of a run is a field here; a run writes the whole thing to ``config.json``
and into every checkpoint, so a run can always be reproduced or resumed from its own files.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import math
from dataclasses import dataclass, field, fields
from typing import Any

from agents.errors import UsageError
from bipedal_mj.domain import STUDY_RANGES

ALGOS = ("ppo", "ppo-icm", "tqc")
ICM_VARIANTS = ("forward", "pathak")
# Evaluation seeds: the reported tables use the test episodes; checkpoints, fine-tunes and
# settings are chosen on the validation episodes, which share none of them (each episode's
# env seed is drawn from (seed, episode number)).
SPLIT_SEEDS = {"test": 1000, "validation": 2000}
POSITIVE_INT_FIELDS = (
    "total_steps",
    "num_envs",
    "batch_size",
    "minibatch_size",
    "update_epochs",
    "icm_feature_dim",
    "validate_episodes",
    "obs_history",
    "buffer_size",
    "gradient_steps",
)
THREAD_FIELDS = ("torch_threads", "env_threads")  # 0: picked from the machine (agents.threads)


@dataclass
class Config:
    """Hyperparameters of one PPO / PPO+ICM run, or of one TQC run (``algo`` tqc: the
    off-policy section's fields, the run's, the networks', ``gamma``, ``fall_reward``,
    ``obs_history`` and the learning-rate fields; ``agents.tqc``).

    How the study's numbers are read (``study`` preset):

    * "batch size 1024" = ``batch_size``: 1024 transitions are collected per update, spread
      over ``num_envs`` parallel environments (``num_steps = batch_size // num_envs`` steps
      each, 16 x 64 in the ``study`` preset).  Advantages are computed over that batch.
    * "epochs 10" = ``update_epochs``: 10 passes over those same 1024 transitions, each pass
      in a fresh random order cut into minibatches of ``minibatch_size`` (256 -> 4 minibatches
      per pass, 40 Adam steps per update for the actor and 40 for the critic).

    Choices the study does not state are marked "not in the study" below.
    """

    # --- run ---------------------------------------------------------------------------
    algo: str = "ppo"
    """``ppo``, ``ppo-icm`` (PPO plus intrinsic curiosity reward) or ``tqc`` (sb3-contrib's
    Truncated Quantile Critics, off-policy; ``agents.tqc``, the ``zoo`` extra)."""
    env_id: str = "PlanarBiped-v1"
    """Gymnasium env id; needs a 1-D Box observation and a Box action space."""
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    """Keyword arguments of the training env (``gymnasium.make_vec(env_id, **env_kwargs)``),
    as JSON on the command line: e.g. ``{"friction_scale_range": [0.7, 1.3]}`` for domain
    randomization (``bipedal_mj.domain``). Evaluation plays the plain ``env_id`` unless told
    otherwise."""
    total_steps: int = 5_000_000
    """Environment steps (transitions, summed over all envs) to train for; rounded up to a
    whole number of updates."""
    seed: int = 0
    """Seeds network init, action noise, minibatch order and every episode's env seed."""
    num_envs: int = 16
    """Environments stepped together (Gymnasium vector API); inference is batched over them."""
    torch_threads: int = 0
    """``torch.set_num_threads`` for the run's PPO updates (its rollouts and validation episodes
    infer on ``agents.threads.INFERENCE_TORCH_THREADS``, 1); 0 = every core the run may use
    (``agents.threads`` says how that measured). Give 1 where other runs share the cores:
    torch's threads then wait on each other (4x slower, measured)."""
    env_threads: int = 0
    """Threads that step an env's native batched vector env (PlanarBiped-v1's), 1 = the
    training process's own; 0 = every core the run may use (``OMP_NUM_THREADS`` where set, as
    Ray sets it for a trial, else the CPU affinity), at most one per env; give 1 to leave the
    other cores to other runs on the box. The run's first line says what it picked. Results
    do not depend on it (the batch is bit-identical at any thread count)."""
    checkpoint_every: float = 60.0
    """Seconds of training between periodic checkpoints (taken at the next update boundary:
    a PPO update, a TQC env step); a checkpoint is also written at the end and after each
    best validation.  0 = at every boundary (for TQC each save writes its replay buffer)."""
    validate_every: int = 0
    """Env steps between validations: the deterministic walker plays ``validate_episodes``
    validation episodes (seed 2000) and the best one so far is kept as the run's walker,
    ``best.pt`` (``agents.validation``); 0 = never, the walker is the last one."""
    validate_episodes: int = 100
    """Validation episodes per validation (``validate_every``); 100 is Gym's solved window."""
    init_from: str | None = None
    """A checkpoint (run directory, file or shipped name such as ``ppo``) whose actor, critic
    and observation statistics the run starts from instead of fresh ones: a curriculum's next
    stage, e.g. the normal-course walker on hardcore courses. The actor's log sigma comes with
    it (``log_std_init`` is not used); optimizers, curiosity and counters start fresh; the
    networks' widths must match, and their ``obs_history`` too unless the checkpoint's is 1 (a
    walker without memory starts one with it, reading the newest observation alone at first).
    A TQC run from a PPO walker takes the actor alone (its critics are of state and action:
    fresh ones), with the observation statistics folded into its first layer and its sigma as
    the noise's; from a TQC walker, its actor, quantile critics, log-sigma head and entropy
    coefficient, with a fresh replay buffer (``agents.tqc_actor.warm_start``; see
    ``actor_frozen_steps``). None = fresh networks."""

    # --- PPO (the study's table) -----------------------------------------------------------
    batch_size: int = 1024
    """Transitions per update (see class docstring); must be a multiple of ``num_envs``."""
    minibatch_size: int = 256
    """Transitions per Adam step inside an epoch (not in the study); must divide
    ``batch_size``. With ``tqc``: the transitions drawn from the replay buffer per gradient
    step."""
    update_epochs: int = 10
    """Passes over the batch per update (the study's "epochs per batch")."""
    actor_lr: float = 1e-4
    """Adam learning rate of the actor (mean network and log sigma); with ``tqc`` of actor,
    critics and entropy coefficient alike (``critic_lr`` must equal it)."""
    critic_lr: float = 2e-4
    """Adam learning rate of the critic."""
    gamma: float = 0.95
    """Discount factor."""
    gae_lambda: float = 0.97
    """GAE lambda."""
    clip_eps: float = 0.2
    """PPO clip range epsilon: ratio clipped to [1 - eps, 1 + eps]."""
    ent_coef: float = 0.0
    """Entropy bonus weight in the actor loss (the study lists none, so 0)."""
    normalize_advantages: bool = True
    """Standardize advantages per minibatch (not in the study; common PPO practice)."""
    max_grad_norm: float | None = None
    """Clip each network's gradient norm to this; None = no clipping (not in the study)."""
    target_kl: float | None = None
    """Stop an update's remaining epochs once an epoch's mean approx KL exceeds this
    (CleanRL's ``target_kl``); None = always run every epoch, as the study does."""
    anneal_lr: bool = False
    """Decay every learning rate (actor, critic, curiosity) linearly to 0 over
    ``total_steps``, as CleanRL's ``anneal_lr``: late updates take smaller steps (not in the
    study). The fraction is 1 - updates done / updates planned, so resuming with a larger
    ``--steps`` raises the rates again and decays them over the new total. ``anneal_steps`` and
    ``lr_end`` shorten the decay and stop it above 0."""
    anneal_steps: int = 0
    """Env steps over which ``anneal_lr`` decays the rates; 0 = ``total_steps``. After them the
    rates hold at ``lr_end`` of their configured values."""
    lr_end: float = 0.0
    """The fraction of each configured learning rate that ``anneal_lr`` decays to, in [0, 1)."""

    # --- networks ----------------------------------------------------------------------------
    actor_hidden: tuple[int, ...] = (256, 128)
    """Actor hidden layer widths (relu); output layer is tanh (the mean mu)."""
    critic_hidden: tuple[int, ...] = (256, 128)
    """Critic hidden layer widths (relu); output is one linear unit."""
    log_std_init: float = 0.0
    """Initial value of the trainable, state-independent log sigma (not in the study)."""
    obs_history: int = 1
    """Memory: actor and critic see the latest this many observations side by side, oldest
    first, reset at each episode's start (``agents.history``); the lidar looks only ahead, so
    a stump just passed is otherwise forgotten. 1 = the current observation alone (the study's
    walker). With ``ppo-icm`` the curiosity module takes and predicts whole stacks, so its
    intrinsic reward grows with this (``icm_eta`` was chosen at 1)."""

    # --- observation standardization -----------------------------------------------------------
    normalize_obs: bool = True
    """Standardize observations with Welford running mean/std before actor and critic."""
    obs_clip: float = 10.0
    """Standardized observations are clipped to [-obs_clip, obs_clip] (value not in the
    study)."""
    normalize_rewards: bool = False
    """Divide the rewards the learner sees by the running std of the discounted return, the
    idea of RL Zoo's VecNormalize reward (``agents.reward_scale``; not in the study). Training
    only: logged returns, evaluation and scores stay the env's rewards."""
    reward_clip: float = 10.0
    """Scaled rewards are clipped to [-reward_clip, reward_clip] (``normalize_rewards``)."""
    fall_reward: float | None = None
    """The learner's reward for a step on which the walker fell, in place of the env's (Box2D's
    -100), before any reward scaling: a smaller fall cost keeps a learner on hardcore courses
    trying obstacles instead of standing still. TD3-FORK's walker trained with -5 for a fall and
    its other rewards x5, which is -1 here with ``normalize_rewards`` (the scaling divides the x5
    out). None = the env's. Training only: logged returns, evaluation and scores stay the env's
    rewards."""

    # --- off-policy (algo = tqc) -------------------------------------------------------------
    buffer_size: int = 1_000_000
    """Transitions the replay buffer holds (RL Zoo's TQC on BipedalWalkerHardcore-v3)."""
    learning_starts: int = 10_000
    """Env steps of uniformly random actions that fill the buffer before the first gradient
    step."""
    tau: float = 0.01
    """Polyak coefficient of the target critics' soft update, per gradient step."""
    gradient_steps: int = 1
    """Gradient steps after each vector step (of ``num_envs`` transitions)."""
    top_quantiles_to_drop: int = 2
    """TQC's truncation: the largest quantiles of each critic net left out of the target
    (sb3-contrib's ``top_quantiles_to_drop_per_net``, 2 of its 25)."""
    ent_coef_init: float = 1.0
    """TQC's entropy coefficient (alpha) at the start, tuned from there toward the target
    entropy of -4 (sb3-contrib's ``ent_coef="auto_X"``; 1.0 is its default and RL Zoo's)."""
    actor_frozen_steps: int = 0
    """Gradient steps at the run's start in which the actor and the entropy coefficient stay
    as they are (learning rate 0) while the critics learn the actor's values: with
    ``init_from``, so that fresh critics do not undo the walker before they know what its
    actions are worth (a tuned alpha would also run away from a walker whose entropy is far
    from the target). Counted in whole ``train`` calls: with ``gradient_steps`` g it is
    rounded up to a multiple of g."""
    anchor_coef: float = 0.0
    """With ``init_from``: the weight w of TD3+BC's term in the actor's loss, w |Q| times the
    mean squared difference between the actor's deterministic action and the walker's, |Q|
    the batch's mean absolute value (TD3+BC's 1/alpha is 0.4; ``agents.tqc_anchor``). 0: none."""
    anchor_steps: int = 0
    """Gradient steps over which ``anchor_coef`` falls linearly to 0, from the actor's first
    update (after ``actor_frozen_steps``; in whole ``train`` calls as those). 0: it stays."""

    # --- curiosity (algo = ppo-icm) ------------------------------------------------------------
    icm_variant: str = "forward"
    """``forward``: the study's module, a forward model f(s, a) -> s' on standardized states;
    ``pathak``: full ICM of Pathak et al. 2017 (encoder phi, inverse and forward model)."""
    icm_lr: float = 1e-4
    """Adam learning rate of the curiosity module."""
    icm_eta: float = 0.1
    """Intrinsic reward scale: r_i = eta / 2 * ||f(s, a) - s'||^2 (in feature space for
    ``pathak``); added to the env reward before GAE."""
    icm_beta: float = 0.2
    """``pathak`` only: loss = (1 - beta) * L_inverse + beta * L_forward."""
    icm_hidden: tuple[int, ...] = (256, 256)
    """Forward-model hidden widths (relu); the ``pathak`` inverse model uses the first one."""
    icm_feature_dim: int = 64
    """``pathak`` only: size of the feature embedding phi(s) (not in the study)."""

    @property
    def num_steps(self) -> int:
        """Steps per env per rollout."""
        return self.batch_size // self.num_envs

    @property
    def num_updates(self) -> int:
        """Updates needed to reach ``total_steps``."""
        return math.ceil(self.total_steps / self.batch_size)

    def lr_fraction(self, updates: int) -> float:
        """The fraction of each configured learning rate for the update after ``updates`` done:
        1 without ``anneal_lr``, else linear from 1 to ``lr_end`` over ``anneal_steps``."""
        if not self.anneal_lr:
            return 1.0
        planned = math.ceil(self.anneal_steps / self.batch_size) or self.num_updates
        return self.lr_end + (1.0 - self.lr_end) * (1.0 - min(1.0, updates / planned))

    def validate(self) -> Config:
        """Raise UsageError on inconsistent values; return self for chaining."""
        if self.algo not in ALGOS:
            raise UsageError(f"unknown algo {self.algo!r}; choose one of {', '.join(ALGOS)}")
        if self.icm_variant not in ICM_VARIANTS:
            raise UsageError(
                f"unknown icm_variant {self.icm_variant!r}; choose one of {', '.join(ICM_VARIANTS)}"
            )
        for name in POSITIVE_INT_FIELDS:
            value = getattr(self, name)
            if not isinstance(value, int) or value <= 0:
                raise UsageError(f"{name} must be a positive integer, got {value!r}")
        for name, zero in (("validate_every", "never"), ("anneal_steps", "total_steps")):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 0:
                raise UsageError(f"{name} must be an integer >= 0 (0: {zero}), got {value!r}")
        for name in THREAD_FIELDS:
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 0:
                raise UsageError(f"{name} must be an integer >= 0 (0: picked), got {value!r}")
        for name in ("actor_frozen_steps", "anchor_coef", "anchor_steps"):
            if self.algo != "tqc" and getattr(self, name):
                raise UsageError(f"{name} is TQC's; {self.algo} takes none: give --algo tqc")
        if self.algo != "tqc" and self.batch_size % self.num_envs:  # PPO's rollout
            raise UsageError(
                f"batch_size ({self.batch_size}) must be a multiple of num_envs ({self.num_envs})"
            )
        if self.algo != "tqc" and self.batch_size % self.minibatch_size:
            raise UsageError(
                f"minibatch_size ({self.minibatch_size}) must divide batch_size ({self.batch_size})"
            )
        if not 0.0 < self.gamma <= 1.0 or not 0.0 <= self.gae_lambda <= 1.0:
            raise UsageError("gamma must be in (0, 1] and gae_lambda in [0, 1]")
        self._check_numbers()
        if self.algo == "tqc":
            self._check_tqc()
        if not isinstance(self.env_kwargs, dict) or not all(
            isinstance(k, str) for k in self.env_kwargs
        ):
            raise UsageError(
                f"env_kwargs must be a dict of keyword arguments, got {self.env_kwargs!r}"
            )
        try:
            json.dumps(self.env_kwargs, allow_nan=False)
        except (TypeError, ValueError) as err:
            raise UsageError(f"env_kwargs must be plain JSON values: {err}") from None
        return self

    def _check_tqc(self) -> None:
        """What TQC cannot do of the PPO settings a user may expect it to take."""
        if self.critic_lr != self.actor_lr:
            raise UsageError(
                "tqc takes one learning rate (sb3-contrib's): give --critic-lr as --actor-lr"
                " (--preset tqc has RL Zoo's TQC settings)"
            )
        for name in ("normalize_obs", "normalize_rewards"):
            if getattr(self, name):
                raise UsageError(
                    f"tqc does not standardize: give --no-{name.replace('_', '-')}"
                    " (--preset tqc has RL Zoo's TQC settings)"
                )
        ppo_only = {"ent_coef": 0.0, "max_grad_norm": None, "target_kl": None}
        for name, default in ppo_only.items():
            if getattr(self, name) != default:  # TQC tunes its entropy itself, clips nothing
                raise UsageError(
                    f"{name} is PPO's; tqc takes none: drop --{name.replace('_', '-')}"
                )
        for name in ("learning_starts", "actor_frozen_steps", "anchor_steps"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 0:
                raise UsageError(f"{name} must be an integer >= 0, got {value!r}")
        if (
            not isinstance(self.top_quantiles_to_drop, int)
            or not 0 <= self.top_quantiles_to_drop < 25
        ):
            raise UsageError(
                "top_quantiles_to_drop must be an integer in [0, 25), got "
                f"{self.top_quantiles_to_drop!r}"
            )
        _check_float("tau", self.tau, low=0.0, high=1.0, open_low=True)
        _check_float("ent_coef_init", self.ent_coef_init, low=0.0, open_low=True)
        _check_float("anchor_coef", self.anchor_coef, low=0.0)
        if self.anchor_coef and self.init_from is None:
            raise UsageError(
                "anchor_coef holds the actor near the walker it starts from: give --init-from"
            )
        if self.anchor_steps and not self.anchor_coef:
            raise UsageError("anchor_steps is the decay of --anchor-coef: give it too")

    def _check_numbers(self) -> None:
        """The float fields finite and in range, the layer widths positive (the command line
        and sweep specs can set any field)."""
        for name in ("actor_lr", "critic_lr", "icm_lr", "clip_eps", "obs_clip", "reward_clip"):
            _check_float(name, getattr(self, name), low=0.0, open_low=True)
        for name in ("checkpoint_every", "ent_coef", "icm_eta"):
            _check_float(name, getattr(self, name), low=0.0)
        _check_float("icm_beta", self.icm_beta, low=0.0, high=1.0)
        _check_float("lr_end", self.lr_end, low=0.0, high=1.0)
        if self.lr_end == 1.0:
            raise UsageError("lr_end must be below 1 (1 is no annealing: --no-anneal-lr)")
        _check_float("log_std_init", self.log_std_init)
        for name in ("max_grad_norm", "target_kl"):
            if getattr(self, name) is not None:
                _check_float(name, getattr(self, name), low=0.0, open_low=True)
        if self.fall_reward is not None:
            _check_float("fall_reward", self.fall_reward)
        for name in ("actor_hidden", "critic_hidden", "icm_hidden"):
            widths = getattr(self, name)
            if not widths or not all(isinstance(w, int) and w > 0 for w in widths):
                raise UsageError(f"{name} must be one or more positive widths, got {widths!r}")

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly dict (tuples become lists)."""
        d = dataclasses.asdict(self)
        return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Config:
        """Inverse of ``to_dict``; unknown keys are an error (they mean another version)."""
        known = {f.name: f for f in fields(cls)}
        unknown = set(d) - set(known)
        if unknown:
            raise UsageError(f"unknown config fields: {', '.join(sorted(unknown))}")
        kwargs = {k: tuple(v) if isinstance(v, list) else v for k, v in d.items()}
        return cls(**kwargs)

    def replace(self, **changes: Any) -> Config:
        """Copy with some fields changed."""
        return dataclasses.replace(self, **changes)


PRESETS: dict[str, Config] = {
    # Exactly the study's table (see the Config docstring for how batch/epochs are read).
    "study": Config(),
    # Throughput preset: 4x the transitions per update with the same number of Adam steps
    # per update (4 minibatches x 10 epochs), so 4x fewer gradient steps per env step and
    # fewer, larger inference batches.  Not yet shown to reach the study preset's score.
    "fast": Config(num_envs=32, batch_size=4096, minibatch_size=1024),
    # The recommended preset: the fast preset's batches with the usual long-horizon PPO
    # settings instead of the study's (gamma 0.99, lambda 0.95, larger learning rates, 8
    # minibatches), annealed to 0 over 6M steps. Without annealing one run in two collapsed
    # late (a KL spike); gradient clipping with a KL stop held runs at 269-280. Annealed over
    # 4M steps (as the shipped ``ppo`` walker, seed 2, was trained) 4 of 7 fresh seeds solved,
    # the rest standing at 280-296 when the rates reached 0; over 6M, 4 of 5 fresh seeds solved
    # and all 5 reached 300 on validation on the way (README). So since 2026-12-20 the run keeps
    # its best walker on 100 validation episodes played every 250k steps, as those five were
    # (best 302-320, one walker's validation moving by up to 16 points between evaluations);
    # the training is the same with or without it (docs/runs.md, issue 28).
    "solve": Config(
        num_envs=32,
        batch_size=4096,
        minibatch_size=512,
        gamma=0.99,
        gae_lambda=0.95,
        actor_lr=3e-4,
        critic_lr=1e-3,
        anneal_lr=True,
        total_steps=6_000_000,
        validate_every=250_000,
    ),
}
# The solve preset on walkers randomized per episode (every knob of ``bipedal_mj.domain`` at its
# study ranges): does a walker trained so cross to Box2D and to perturbed walkers better than a
# plain one? (docs/randomization.md; its runs predate validate_every and kept their last
# walkers.) Like the solve preset it now keeps its best walker on validation episodes, played
# on the plain env: the env it is for.
PRESETS["solve-randomized"] = dataclasses.replace(
    PRESETS["solve"], env_kwargs={k: list(v) for k, v in STUDY_RANGES.items()}
)
# The candidate for the 5-minute goal (issue 28): the solve preset with its learning rates
# annealed over the first 3M steps to a tenth, then held there. On the tuning seeds 100-105,
# screened to 3M steps, its validation average reached 300 on 4 of 6 (median first crossing
# 2.38M steps), the solve preset's on 2 of 4 of the same seeds, and the same schedule over
# 2M steps on 2 of 6 (docs/runs.md, "The learning-rate schedule"). The solve preset's ten fresh
# seeds crossed as early (median 2.38M), and on seeds 610-611 of the harness the two split one
# each way: "not slower", not shown faster. Its three harness seeds (610-612) solved, median
# 3.7 min (benchmarks/RESULTS.md). On ten fresh seeds (520-529,
# sweeps/solve_quick_fresh_seeds.yaml) it solved 8 (the two short at 296.1 and 297.6, each
# falling in 1 of 100), against the solve preset's 10 of 10, and its validation first
# reached 300 later (median 3.63M steps against 2.38M): it stays a candidate, not the
# recommended preset.
PRESETS["solve-quick"] = dataclasses.replace(PRESETS["solve"], anneal_steps=3_000_000, lr_end=0.1)
# RL Zoo's TQC for BipedalWalkerHardcore-v3 (rl_zoo3 2.9.2's tqc.yml, "almost tuned" there; its
# benchmark: 235 after 2M steps): one env, one gradient step per step, the rate annealed to 0,
# 400-300 networks, no standardization; validation every 100k steps and checkpoints (model,
# buffer, envs: hundreds of MB) every 15 minutes.
PRESETS["tqc"] = Config(
    algo="tqc",
    env_id="PlanarBipedHardcore-v1",
    total_steps=2_000_000,
    num_envs=1,
    minibatch_size=256,
    actor_lr=7.3e-4,
    critic_lr=7.3e-4,
    gamma=0.99,
    anneal_lr=True,
    actor_hidden=(400, 300),
    critic_hidden=(400, 300),
    normalize_obs=False,
    checkpoint_every=900.0,
    validate_every=100_000,
)
# The shipped ``ppo-icm`` walker's settings: the solve preset with Pathak et al.'s curiosity
# module (encoder, inverse and forward model) at eta 0.001 (sweeps/icm_eta.yaml: at the study's
# eta 0.1 the bonus on standardized observations is 30-60 % of the env reward per step). Chosen
# over the study's forward model on validation episodes (seed 2000), seeds 10 and 11 of each:
# 309.6 against 298.9 on average (PPO's solve preset: 310.7); the shipped walker is seed 10
# (README, docs/runs.md). Until 2026-12-15 this preset had the forward model. It keeps the
# 4M steps it was chosen with (the solve preset now trains over 6M); it inherits the solve
# preset's validation (its best walker on validation episodes), which the shipped walker's
# run predates.
PRESETS["solve-icm"] = dataclasses.replace(
    PRESETS["solve"],
    algo="ppo-icm",
    icm_variant="pathak",
    icm_eta=0.001,
    total_steps=4_000_000,
)


def _check_float(
    name: str, value: Any, low: float | None = None, high: float | None = None, open_low=False
) -> None:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise UsageError(f"{name} must be a finite number, got {value!r}")
    if low is not None and (value <= low if open_low else value < low):
        raise UsageError(f"{name} must be {'>' if open_low else '>='} {low:g}, got {value!r}")
    if high is not None and value > high:
        raise UsageError(f"{name} must be <= {high:g}, got {value!r}")


# Presets that were renamed, and their new names: an old name is refused with the new one.
RENAMED_PRESETS = {"seed": "study"}


def check_preset(name: str, where: str = "") -> None:
    """UsageError unless ``name`` is a preset, naming the new name of a renamed one."""
    prefix = f"{where}: " if where else ""
    if name in RENAMED_PRESETS:
        raise UsageError(f"{prefix}preset {name!r} is now called {RENAMED_PRESETS[name]!r}")
    if name not in PRESETS:
        raise UsageError(
            f"{prefix}unknown preset {name!r}; choose one of {', '.join(sorted(PRESETS))}"
        )


def get_preset(name: str) -> Config:
    """A fresh copy of the named preset; UsageError for an unknown or renamed name."""
    check_preset(name)
    try:
        return copy.deepcopy(PRESETS[name])  # its env_kwargs too: a dict, which replace() shares
    except KeyError:
        raise UsageError(
            f"unknown preset {name!r}; choose one of {', '.join(sorted(PRESETS))}"
        ) from None
