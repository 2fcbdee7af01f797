"""Report section 2: the same controllers, unchanged, on both envs over the same seeds.

Controllers: zero action, uniform random actions (seeded by the episode seed, so both envs see
the same action sequence), and Box2D's hand-written walker ``BipedalWalkerHeuristics`` with the
protocol of Gymnasium's ``bipedal_walker.py`` ``__main__``: the first action is zeros, then each
action is the heuristic of the latest observation.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from bipedal_mj.constants import FPS, INIT_X, TERRAIN_END_X
from bipedal_mj.heuristic import HeuristicWalker
from comparison.common import ENV_IDS, SHORT, Spread, fmt, md_table
from comparison.trajectories import BOX2D_ID

CONTROLLERS = ("zero", "random", "heuristic")
Policy = Callable[[np.ndarray], np.ndarray]


def make_policy(name: str, seed: int) -> Policy:
    """A fresh controller for one episode with ``seed``."""
    if name == "zero":
        return lambda obs: np.zeros(4, dtype=np.float32)
    if name == "random":
        rng = np.random.default_rng(seed)
        return lambda obs: rng.uniform(-1, 1, 4).astype(np.float32)
    if name == "heuristic":
        return HeuristicWalker()
    raise ValueError(f"unknown controller {name!r}; choose one of {CONTROLLERS}")


@dataclass
class Episode:
    """One episode's outcome."""

    ret: float
    length: int
    fallen: bool
    distance: float  # hull x at the end minus at the start
    observations: np.ndarray = field(repr=False)  # (length, 24), every observation seen
    phases: tuple[str, ...] = field(default=(), repr=False)  # the heuristic's, per action

    @property
    def speed(self) -> float:
        """Mean forward speed over the episode, m/s."""
        return self.distance / (self.length / FPS) if self.length else 0.0


def _x_and_fall(env: gym.Env, info: dict, terminated: bool) -> tuple[float, bool]:
    if env.spec is not None and env.spec.id == BOX2D_ID:
        u = env.unwrapped
        x = float(u.hull.position[0])
        return x, bool(terminated and (u.game_over or x < 0))
    return float(info["x_position"]), bool(info["fallen"])


def run_episode(env: gym.Env, controller: str, seed: int, max_steps: int | None = None) -> Episode:
    """Play one episode of ``controller`` from ``reset(seed=seed)``."""
    obs, info = env.reset(seed=seed)
    x0, _ = _x_and_fall(env, info, False)
    if env.spec is not None and env.spec.id == BOX2D_ID:
        x0 = float(env.unwrapped.hull.position[0])
    policy = make_policy(controller, seed)
    action = np.zeros(4, dtype=np.float32)  # Gymnasium's protocol: the first action is zeros
    total, steps, fallen, x = 0.0, 0, False, x0
    seen = [obs]
    phases: list[str] = []
    while True:
        obs, reward, terminated, truncated, info = env.step(action)
        total += float(reward)
        steps += 1
        seen.append(obs)
        x, fallen = _x_and_fall(env, info, terminated)
        if terminated or truncated or (max_steps is not None and steps >= max_steps):
            break
        action = policy(obs)
        if isinstance(policy, HeuristicWalker):
            phases.append(policy.phase)
    seen_obs = np.asarray(seen, dtype=np.float32)
    return Episode(total, steps, fallen, x - x0, seen_obs, tuple(phases))


def phase_lengths(episodes: list[Episode], skip: int = 100) -> dict[str, float]:
    """Mean length in steps of each heuristic gait phase, after each episode's first ``skip``
    steps (the start-up from standing) and without the phase an episode ended in."""
    runs: dict[str, list[int]] = {}
    for ep in episodes:
        start = None  # where the current phase began, once one began at or after `skip`
        for t in range(max(skip, 1), len(ep.phases)):
            if ep.phases[t] != ep.phases[t - 1]:
                if start is not None:
                    runs.setdefault(ep.phases[t - 1], []).append(t - start)
                start = t
    return {name: float(np.mean(v)) for name, v in sorted(runs.items())}


@dataclass
class ControllerResults:
    """Episodes per (controller, env id), all over ``seeds``."""

    seeds: list[int]
    episodes: dict[tuple[str, str], list[Episode]]

    def get(self, controller: str, env_id: str) -> list[Episode]:
        return self.episodes[(controller, env_id)]

    def spread(self, controller: str, env_id: str, what: str) -> Spread:
        eps = self.get(controller, env_id)
        values = {
            "return": [e.ret for e in eps],
            "length": [e.length for e in eps],
            "fall": [float(e.fallen) for e in eps],
            "distance": [e.distance for e in eps],
            "speed": [e.speed for e in eps],
        }[what]
        return Spread.of(values)


def run_controllers(
    seeds: list[int],
    controllers: tuple[str, ...] = CONTROLLERS,
    env_ids: tuple[str, ...] = ENV_IDS,
    log: Callable[[str], None] = print,
) -> ControllerResults:
    """Every controller on every env over ``seeds``."""
    out: dict[tuple[str, str], list[Episode]] = {}
    for env_id in env_ids:
        env = gym.make(env_id)
        for c in controllers:
            out[(c, env_id)] = [run_episode(env, c, s) for s in seeds]
            log(f"  {c:9s} on {env_id}: {len(seeds)} episodes")
        env.close()
    return ControllerResults(list(seeds), out)


def heuristic_episodes(env_id: str, seeds: Iterable[int], **env_kwargs: Any) -> list[Episode]:
    """The heuristic walker over ``seeds`` in one env made from ``env_id`` and ``env_kwargs``,
    the seeds played one after another."""
    env = gym.make(env_id, **env_kwargs)
    episodes = [run_episode(env, "heuristic", s) for s in seeds]
    env.close()
    return episodes


def box2d_in_fresh_envs(seeds: list[int]) -> list[Episode]:
    """Box2D's heuristic walker over ``seeds``, each episode in a newly made env.

    Box2D's result on a seed depends on what its world (which outlives ``reset()``) simulated
    before, so these differ from the same seeds played one after another.
    """
    episodes = []
    for s in seeds:
        env = gym.make(BOX2D_ID)
        episodes.append(run_episode(env, "heuristic", s))
        env.close()
    return episodes


@dataclass(frozen=True)
class Check:
    """Whether one MuJoCo statistic lies within Box2D's spread."""

    what: str
    box2d: Spread
    mujoco: Spread
    low: float
    high: float

    @property
    def ok(self) -> bool:
        return self.low <= self.mujoco.mean <= self.high


def heuristic_checks(results: ControllerResults) -> list[Check]:
    """The issue's test: MuJoCo's mean return, fall rate and distance within Box2D's spread.

    The spread of return and distance is Box2D's episode-to-episode standard deviation around
    its mean; that of the fall rate is the 95% binomial interval of Box2D's rate for as many
    episodes (p +- 2 sqrt(p (1 - p) / n)).
    """
    checks = []
    for what in ("return", "fall", "distance"):
        b = results.spread("heuristic", ENV_IDS[0], what)
        m = results.spread("heuristic", ENV_IDS[1], what)
        if what == "fall":
            half = 2 * np.sqrt(max(b.mean * (1 - b.mean), 0.25 / b.n) / b.n)
        else:
            half = b.std
        checks.append(Check(what, b, m, b.mean - half, b.mean + half))
    return checks


def section(
    results: ControllerResults,
    box2d_fresh: list[Episode] | None = None,
    many: ControllerResults | None = None,
) -> tuple[str, list[Check]]:
    """Markdown of section 2 and the heuristic checks (``box2d_fresh``: see
    ``box2d_in_fresh_envs``; ``many``: the heuristic on both envs over more seeds)."""
    rows = []
    for c in CONTROLLERS:
        if (c, ENV_IDS[0]) not in results.episodes:
            continue
        for env_id in ENV_IDS:
            s = {w: results.spread(c, env_id, w) for w in ("return", "length", "fall")}
            d, v = results.spread(c, env_id, "distance"), results.spread(c, env_id, "speed")
            rows.append(
                [
                    c,
                    SHORT[env_id],
                    s["return"].fmt(1),
                    f"{s['return'].min:.1f} / {s['return'].max:.1f}",
                    s["length"].fmt(0),
                    fmt(s["fall"].mean, 2),
                    d.fmt(1),
                    v.fmt(2),
                ]
            )
    seeds = results.seeds
    text = [
        f"Seeds {seeds[0]}-{seeds[-1]} ({len(seeds)} episodes per controller and env); the "
        "random controller draws its actions from the episode seed, so both envs get the same "
        "actions; the heuristic is Gymnasium's `BipedalWalkerHeuristics`, first action zeros.",
        "",
        md_table(
            [
                "controller",
                "env",
                "return (mean ± std)",
                "min / max",
                "length",
                "fall rate",
                "distance",
                "speed (m/s)",
            ],
            rows,
        ),
    ]
    checks = heuristic_checks(results) if ("heuristic", ENV_IDS[0]) in results.episodes else []
    if checks:
        text += [
            "",
            "**Heuristic walker: does PlanarBiped-v1 lie within Box2D's spread?** (return and "
            "distance: Box2D's mean ± one episode standard deviation; fall rate: Box2D's rate ± "
            "its 95% binomial interval for this many episodes.)",
            "",
            md_table(CHECK_HEADER, _check_rows(checks)),
            "",
            "Per seed (return Box2D / MuJoCo): "
            + ", ".join(
                f"{s}: {b.ret:.0f}/{m.ret:.0f}"
                for s, b, m in zip(
                    seeds,
                    results.get("heuristic", ENV_IDS[0]),
                    results.get("heuristic", ENV_IDS[1]),
                    strict=True,
                )
            )
            + ". The walk is chaotic: the same seed gives unrelated outcomes on the two envs "
            "(and on Box2D under tiny perturbations), so only the distributions compare.",
        ]
        if box2d_fresh:
            ret = Spread.of([e.ret for e in box2d_fresh])
            fall = np.mean([e.fallen for e in box2d_fresh])
            dist = Spread.of([e.distance for e in box2d_fresh])
            text += [
                "",
                "Box2D is not reproducible across runs: its result on a seed depends on what "
                "its world simulated before. The same seeds, each in a newly made "
                f"BipedalWalker-v3: return {ret.fmt(1)}, fall rate {fall:.2f}, distance "
                f"{dist.fmt(1)} (above: played after the zero and random controllers' episodes).",
            ]
        if many is not None:
            text += ["", _checks_table(heuristic_checks(many), many)]
        phases = {e: phase_lengths(results.get("heuristic", e)) for e in ENV_IDS}
        names = sorted(set(phases[ENV_IDS[0]]) | set(phases[ENV_IDS[1]]))
        text += [
            "",
            "The heuristic's gait phases (Box2D's state machine), mean length in steps once "
            "under way (after step 100): the walker stays on one leg until the supporting "
            "leg is behind it, so a longer phase means it tips forward over its stance foot "
            "more slowly.",
            "",
            md_table(
                ["phase", *(SHORT[e] for e in ENV_IDS)],
                [[n, *(fmt(phases[e].get(n, float("nan")), 1) for e in ENV_IDS)] for n in names],
            ),
        ]
    return "\n".join(text), checks


CHECK_HEADER = ["quantity", "Box2D", "MuJoCo", "Box2D spread", "within"]


def _check_rows(checks: list[Check]) -> list[list[str]]:
    return [
        [
            ch.what,
            fmt(ch.box2d.mean, 2),
            fmt(ch.mujoco.mean, 2),
            f"[{ch.low:.2f}, {ch.high:.2f}]",
            "yes" if ch.ok else "**no**",
        ]
        for ch in checks
    ]


def _checks_table(checks: list[Check], results: ControllerResults) -> str:
    """The same check over ``results``' (more) seeds, with speed and finished walks beside it."""
    seeds = results.seeds
    # The course ends TERRAIN_END_X - INIT_X ahead of the start (a hull 1 short still counts).
    end = TERRAIN_END_X - INIT_X - 1.0
    finished = {
        e: np.mean([not ep.fallen and ep.distance > end for ep in results.get("heuristic", e)])
        for e in ENV_IDS
    }
    speed = {e: results.spread("heuristic", e, "speed") for e in ENV_IDS}
    rows = _check_rows(checks)
    rows.append(["speed (m/s)", speed[ENV_IDS[0]].fmt(2), speed[ENV_IDS[1]].fmt(2), "", ""])
    rows.append(["reached the course's end", *(f"{finished[e]:.2f}" for e in ENV_IDS), "", ""])
    return "\n".join(
        [
            f"The same check over seeds {seeds[0]}-{seeds[-1]} ({len(seeds)} episodes per env; "
            "the fall rate's interval narrows with the count):",
            "",
            md_table(CHECK_HEADER, rows),
        ]
    )
