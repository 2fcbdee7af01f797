"""Do walkers trained on randomized walkers cross to Box2D and to perturbed walkers better?

Each walker (a run directory, checkpoint or shipped name) plays its deterministic policy on the
test episodes (seed 1000; nothing in the study was chosen on them), or with ``--split
validation`` on the validation episodes (seed 2000: the ones to choose ranges on), of:

* ``PlanarBiped-v1``, the default id, plain;
* Box2D's ``BipedalWalker-v3``;
* three perturbed PlanarBiped-v1 walkers, each one knob of ``bipedal_mj.domain`` fixed beyond
  the training ranges of the ``solve-randomized`` preset (``STUDY_RANGES``), set before any
  evaluation: a hull 1.3x as heavy (training: 0.8-1.2 per body), ground friction 0.5x
  (0.7-1.3), motor torque 0.75x (0.8-1.1).

It prints each walker's mean return with its standard error and fall rate per env, then per group
(plain, randomized) each walker's score on Box2D as a share of its default-id score, and what
each perturbation costs it, with the groups' means and their spread over seeds; and the goals:
randomized walkers keep >= 97 % of their score on Box2D, and lose less than the plain ones on
every perturbation, at no more than 1.5x the plain walkers' training steps.

    python -m comparison.studies.randomization --plain RUN ... --randomized RUN ...
        [--episodes 200] [--split test|validation] [--out DIR]

Each evaluation is written to ``DIR/<walker>-on-<env>.eval.json`` as it finishes (``agents
evaluate --json``'s format) and read back instead of rerun, so a killed study resumes; within
``DIR`` a walker is known by its folder's (or file's) name, so give two walkers two names (a
run's ``walker.pt``, ``best.pt`` or ``checkpoint.pt`` goes by its folder's).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from agents.config import SPLIT_SEEDS

PERTURBATIONS: dict[str, dict] = {
    "heavier hull": {"body_mass_scale_range": [[1.3, 1.3]] + [[1.0, 1.0]] * 4},
    "slippery ground": {"friction_scale_range": [0.5, 0.5]},
    "weaker motors": {"motor_torque_scale_range": [0.75, 0.75]},
}
# Short name (file names), env id, env keywords.
ENVS = [
    ("v1", "PlanarBiped-v1", {}),
    ("box2d", "BipedalWalker-v3", {}),
    *((name.replace(" ", "-"), "PlanarBiped-v1", kw) for name, kw in PERTURBATIONS.items()),
]
BOX2D_GOAL = 0.97  # share of the default-id score a randomized walker keeps on Box2D
STEPS_GOAL = 1.5  # randomized training steps / plain training steps, at most


# Checkpoint file names that say which file of a run it is, not which walker: such a walker is
# known by its run's folder (docs/.../narrow-seed80/walker.pt is narrow-seed80).
RUN_FILE_NAMES = {"walker.pt", "best.pt", "checkpoint.pt"}


def walker_name(walker: str) -> str:
    path = Path(walker)
    return path.parent.name if path.name in RUN_FILE_NAMES else path.name.removesuffix(".pt")


def evaluation(
    walker: str, env: tuple[str, str, dict], episodes: int, out: Path, seed: int
) -> dict:
    """``walker`` on ``env``'s episodes from ``seed`` on, from ``out`` when evaluated before."""
    short, env_id, env_kwargs = env
    path = out / f"{walker_name(walker)}-on-{short}.eval.json"
    if path.exists():
        saved = json.loads(path.read_text())
        same = (saved["env_id"], saved["episodes"], saved["seed"]) == (env_id, episodes, seed)
        if same and saved.get("env_kwargs", {}) == env_kwargs:
            return saved
    from agents.evaluate import evaluate

    evaluate(
        walker, episodes, seed=seed, env_id=env_id, env_kwargs=env_kwargs or None, json_out=path
    )
    return json.loads(path.read_text())


def training_steps(walker: str) -> int | None:
    """Steps the walker's run trained for (None for a shipped name or a bare file)."""
    config = Path(walker) / "config.json"
    return json.loads(config.read_text())["total_steps"] if config.exists() else None


def summarize(groups: dict[str, list[str]], results: dict[str, dict[str, dict]]) -> list[str]:
    """The study's tables, as lines of Markdown."""
    lines = ["| walker | group | " + " | ".join(short for short, _, _ in ENVS) + " |"]
    lines.append("|---|---|" + "---|" * len(ENVS))
    for group, walkers in groups.items():
        for w in walkers:
            cells = []
            for short, _, _ in ENVS:
                r = np.asarray(results[w][short]["returns"])
                falls = np.mean(results[w][short]["fallen"])
                se = r.std(ddof=1) / np.sqrt(len(r))
                cells.append(f"{r.mean():.1f} +- {se:.1f} ({falls:.0%} falls)")
            lines.append(f"| {walker_name(w)} | {group} | " + " | ".join(cells) + " |")
    lines += ["", "Share of the default-id score kept (each walker; group mean, min-max):", ""]
    shares_head = ["Box2D"] + list(PERTURBATIONS)
    lines.append("| group | " + " | ".join(shares_head) + " |")
    lines.append("|---|" + "---|" * len(shares_head))
    shares: dict[str, dict[str, np.ndarray]] = {}
    for group, walkers in groups.items():
        base = np.array([results[w]["v1"]["average"] for w in walkers])
        shares[group] = {
            name: np.array([results[w][short]["average"] for w in walkers]) / base
            for name, short in zip(shares_head, [s for s, _, _ in ENVS[1:]], strict=True)
        }
        cells = [
            f"{v.mean():.3f} ({v.min():.3f}-{v.max():.3f}; {', '.join(f'{x:.3f}' for x in v)})"
            for v in shares[group].values()
        ]
        lines.append(f"| {group} | " + " | ".join(cells) + " |")
    if {"plain", "randomized"} <= shares.keys():
        lines += ["", "Goals:"]
        box2d = shares["randomized"]["Box2D"]
        lines.append(
            f"- randomized walkers keep >= {BOX2D_GOAL:.0%} on Box2D: "
            f"{int((box2d >= BOX2D_GOAL).sum())} of {len(box2d)} "
            f"({'met' if (box2d >= BOX2D_GOAL).all() else 'not met'})"
        )
        for name in PERTURBATIONS:
            kept_r, kept_p = shares["randomized"][name].mean(), shares["plain"][name].mean()
            verdict = "met" if kept_r > kept_p else "not met"
            lines.append(
                f"- {name}: randomized lose {1 - kept_r:.1%}, plain {1 - kept_p:.1%} ({verdict})"
            )
        steps = {g: [training_steps(w) for w in ws] for g, ws in groups.items()}
        if None not in steps["plain"] + steps["randomized"]:
            ratio = np.mean(steps["randomized"]) / np.mean(steps["plain"])
            verdict = "met" if ratio <= STEPS_GOAL else "not met"
            lines.append(f"- training steps, randomized / plain: {ratio:.2f}x ({verdict})")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plain", nargs="+", default=[], help="walkers trained without it")
    parser.add_argument("--randomized", nargs="+", default=[], help="walkers trained with it")
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument(
        "--split", choices=sorted(SPLIT_SEEDS), default="test", help="whose episodes to play"
    )
    parser.add_argument("--out", default="docs/randomization/evals", help="evaluations' folder")
    args = parser.parse_args()
    seed = SPLIT_SEEDS[args.split]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    groups = {"plain": args.plain, "randomized": args.randomized}
    groups = {g: ws for g, ws in groups.items() if ws}
    print(f"{args.episodes} {args.split} episodes (seed {seed}), deterministic policies")
    results: dict[str, dict[str, dict]] = {}
    for walkers in groups.values():
        for w in walkers:
            results[w] = {env[0]: evaluation(w, env, args.episodes, out, seed) for env in ENVS}
    print("\n".join(summarize(groups, results)))


if __name__ == "__main__":
    main()
