"""A warm-started TQC actor held near the walker it started from: TD3+BC's term in its loss.

A TQC actor started from a walker (``Config.init_from``) unlearns it within a few hundred
gradient steps of its first update (``docs/hardcore/README.md``, third series): the fresh
critics' values of actions away from the walker's are guesses, and the actor follows them.
TD3+BC (Fujimoto and Gu 2021, arXiv 2106.06860) holds an actor near known actions by adding
their squared distance to its loss, weighted by the critics' scale so that the weight means
the same whatever the rewards:

    actor loss = mean(alpha log pi(a|s) - Q(s, a)) + w |Q| mean((mu(s) - mu_0(s))^2)

mu the actor's deterministic action, mu_0 the walker's, the second mean over the batch and the
action's 4 values (TD3+BC's mean squared error), |Q| the batch's mean absolute
Q(s, a ~ pi(s)) (a constant), w = ``Config.anchor_coef``. TD3+BC's loss, -(2.5 / |Q|) Q + mse,
is this one with w = 1 / 2.5 = 0.4 times 2.5 / |Q| (a scale that Adam's steps nearly ignore).
w falls linearly to 0 over ``Config.anchor_steps`` gradient steps from the actor's first update
(kickstarting's annealed teacher, Schmitt et al. 2018, arXiv 1803.03835): the walker is a place
to start from, which the critics may lead away from once they know its neighbourhood.

sb3-contrib's ``TQC.train`` is one long method; rather than copy it, the term joins through two
hooks: the critic's forward hook keeps the states and values of its latest call whose actions
carry gradients (the actor loss's Q(s, pi(s)); its other calls are on the buffer's actions), and
the actor optimizer's step pre-hook adds the term's gradient to the actor loss's.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import torch

from agents.errors import CheckpointError
from agents.networks import Actor
from agents.tqc_actor import blank_actor

if TYPE_CHECKING:
    from sb3_contrib import TQC


class Anchor:
    """The term on ``model``'s actor (a ``WarmStartTQC``) toward ``walker`` (``Actor``, the warm
    start's actions; kept still): ``coef`` and ``steps`` are the config's ``anchor_coef`` and
    ``anchor_steps``. Its hooks hold it, and through it the model, for as long as the critic
    and the optimizer live (so a deepcopy of either copies the model too)."""

    def __init__(self, model: TQC, walker: Actor, coef: float, steps: int) -> None:
        self.model, self.walker = model, walker.requires_grad_(False)
        self.coef, self.steps = coef, steps
        self._batch: tuple[torch.Tensor, torch.Tensor] | None = None
        self.hooks = (
            model.critic.register_forward_hook(self._keep_batch),
            model.actor.optimizer.register_step_pre_hook(self._add_gradient),
        )

    def weight(self, updates: int) -> float:
        """w in the ``train`` call after ``updates`` gradient steps: 0 while the actor is
        frozen (``actor_frozen_steps``), then ``coef`` falling linearly to 0 over ``steps`` of
        them (``steps`` 0: it stays)."""
        frozen = self.model.actor_frozen_steps
        if updates < frozen:  # the actor's learning rate is 0: nothing to hold
            return 0.0
        if self.steps == 0:
            return self.coef
        return self.coef * max(0.0, 1.0 - (updates - frozen) / self.steps)

    def distance(self, states: torch.Tensor) -> float:
        """mean((mu(s) - mu_0(s))^2) over ``states``: how far the actor has gone."""
        with torch.no_grad():
            ours = self.model.actor(states, deterministic=True)
            return float((ours - self.walker(states)).square().mean())

    def _keep_batch(self, _critic: Any, inputs: tuple[torch.Tensor, ...], out: Any) -> None:
        states, actions = inputs
        if actions.requires_grad:  # the actor loss's call
            self._batch = states.detach(), out.detach().mean(dim=(1, 2)).abs().mean()

    def _add_gradient(self, _optimizer: Any, _args: Any, _kwargs: Any) -> None:
        batch, self._batch = self._batch, None
        weight = self.weight(self.model._n_updates)  # noqa: SLF001 (counted per train call)
        if weight == 0.0:
            return
        if batch is None:
            raise RuntimeError(
                "anchor: the actor's step came without the critic's Q(s, pi(s)) before it; "
                "sb3-contrib's TQC.train is not the one this term was written for"
            )
        states, q_scale = batch
        with torch.enable_grad():
            ours = self.model.actor(states, deterministic=True)
            with torch.no_grad():
                theirs = self.walker(states)
            (weight * q_scale * (ours - theirs).square().mean()).backward()

    def state_dict(self) -> dict[str, torch.Tensor]:
        """The walker's actor, for the run's checkpoint (the warm start's file may move)."""
        return self.walker.state_dict()


def restored_walker(state: Any, input_dim: int, act_dim: int, hidden: tuple[int, ...]) -> Actor:
    """The anchor's walker from a checkpoint's ``anchor``; CheckpointError if it does not fit."""
    walker = blank_actor(input_dim, act_dim, hidden)
    try:
        walker.load_state_dict(state)
    except Exception as err:  # noqa: BLE001 (not a dict, wrong keys or shapes)
        raise CheckpointError(f"the checkpoint's anchor does not fit this run: {err}") from None
    if not all(torch.isfinite(v).all() for v in walker.state_dict().values()):
        raise CheckpointError("the checkpoint's anchor holds non-finite weights")
    return walker
