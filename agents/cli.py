"""Command line: ``python -m agents train|evaluate|record|plot|demo|sweep|export``.

User errors (bad arguments, unknown env or preset, missing or mismatched checkpoint) print
one ``error: ...`` line and exit non-zero; they never show a traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from agents.config import ALGOS, PRESETS, SPLIT_SEEDS, Config
from agents.config_flags import (
    add_config_flags,
    config_changes,
    flag,
    json_object,
    positive_int,
)
from agents.errors import AgentsError, UsageError


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m agents", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)

    t = sub.add_parser("train", help="train a PPO, PPO+ICM or TQC agent")
    t.add_argument("--preset", default=None, help=f"one of {', '.join(PRESETS)} (default study)")
    add_config_flags(t)
    t.add_argument("--out", default=None, help="run directory (default runs/ALGO_ENV_seedS)")
    t.add_argument(
        "--resume",
        default=None,
        metavar="RUN",
        help="continue the run in this directory from its last checkpoint",
    )
    t.add_argument(
        "--no-progress", action="store_true", help="hide the progress bar (a TQC run shows none)"
    )

    e = sub.add_parser("evaluate", help="the study's test table for a checkpoint")
    e.add_argument("checkpoint", help="checkpoint file or run directory")
    e.add_argument("--episodes", type=positive_int, default=1000)
    e.add_argument(
        "--stochastic", action="store_true", help="sample actions (default: mean action)"
    )
    which = e.add_mutually_exclusive_group()
    which.add_argument(
        "--split",
        choices=tuple(SPLIT_SEEDS),
        default="test",
        help="test episodes (seed 1000, for reported tables) or validation episodes (seed "
        "2000, for choosing checkpoints and settings)",
    )
    which.add_argument("--seed", type=int, default=None, help="other episodes than the splits")
    e.add_argument("--num-envs", type=positive_int, default=16)
    e.add_argument("--env", default=None, help="evaluate on another env with the same spaces")
    e.add_argument("--json", default=None, metavar="PATH", help="also write results as JSON")
    e.add_argument(
        "--env-kwargs", type=json_object, default=None, metavar="JSON",
        help='the env\'s keyword arguments, e.g. \'{"friction_scale_range": [0.5, 0.5]}\' for '
        "slippery ground (default: none, whatever the run trained with)",
    )  # fmt: skip

    r = sub.add_parser("record", help="headless MP4 of the policy walking")
    r.add_argument("checkpoint", help="checkpoint file or run directory")
    r.add_argument("--out", default="walk.mp4")
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--max-steps", type=positive_int, default=None)
    r.add_argument("--stochastic", action="store_true")
    r.add_argument("--env", default=None)

    pl = sub.add_parser("plot", help="training figures of one or more runs as PNG")
    pl.add_argument("runs", nargs="+", help="run directories")
    pl.add_argument("--out", default="training.png")
    pl.add_argument("--smooth", type=positive_int, default=100, help="window in episodes")

    d = sub.add_parser(
        "demo", help="the shipped walker's table and video, then a short new training run's"
    )
    d.add_argument("--preset", default="solve", help="preset of the new run (default solve)")
    d.add_argument("--algo", choices=ALGOS, default=None, help="default: the preset's (ppo)")
    d.add_argument("--env", default=Config.env_id)
    d.add_argument("--steps", type=positive_int, default=200_000)
    d.add_argument("--episodes", type=positive_int, default=100)
    d.add_argument("--seed", type=int, default=0)
    d.add_argument("--out", default="runs/demo")
    d.add_argument("--video", default=None, help="default OUT/walk.mp4")

    sw = sub.add_parser("sweep", help="hyperparameter sweep on Ray Tune (resumes if OUT has one)")
    sw.add_argument("spec", help="sweep spec YAML (see sweeps/*.yaml)")
    sw.add_argument("--out", default=None, help="sweep folder (default sweeps/NAME)")
    sw.add_argument(
        "--address",
        default=None,
        help="join this Ray cluster (auto, HOST:PORT, ray://HOST:PORT); default: a local Ray",
    )
    sw.add_argument(
        "--num-cpus",
        type=positive_int,
        default=None,
        help="CPUs of the local Ray (default: the cores available)",
    )
    sw.add_argument("--verbose", type=int, choices=(0, 1, 2), default=1, help="Tune's verbosity")

    ex = sub.add_parser("export", help="a run's policy alone, small enough to ship by name")
    ex.add_argument("checkpoint", help="checkpoint file or run directory")
    ex.add_argument("--name", required=True, help="ships as agents/pretrained/NAME.pt")
    return p


def cmd_train(args: argparse.Namespace) -> int:
    from agents.config import get_preset
    from agents.train import resume, train
    from agents.vecenv import check_env_id

    changes = config_changes(args)
    if args.resume is not None:
        fixed = [flag(name) for name in changes if name != "total_steps"]
        fixed += [f"--{name}" for name in ("out", "preset") if getattr(args, name) is not None]
        if fixed:
            raise UsageError(f"--resume continues the saved config; drop {', '.join(fixed)}")
        run = Path(args.resume)
        if not run.is_dir():
            raise UsageError(f"--resume: no run directory {run}")
        resume(run, changes.get("total_steps"), progress=not args.no_progress)
        return 0

    cfg = get_preset(args.preset or "study").replace(**changes).validate()
    check_env_id(cfg.env_id)
    out = Path(args.out or f"runs/{cfg.algo}_{cfg.env_id}_seed{cfg.seed}")
    train(cfg, out, progress=not args.no_progress)
    return 0


def cmd_evaluate(args: argparse.Namespace) -> int:
    from agents.checkpoint import resolve
    from agents.evaluate import evaluate, format_table

    result = evaluate(
        args.checkpoint,
        args.episodes,
        stochastic=args.stochastic,
        seed=SPLIT_SEEDS[args.split] if args.seed is None else args.seed,
        num_envs=args.num_envs,
        env_id=args.env,
        json_out=args.json,
        env_kwargs=args.env_kwargs,
    )
    # A run directory: say which of its checkpoints is its walker (best.pt or checkpoint.pt).
    source = resolve(args.checkpoint) if Path(args.checkpoint).is_dir() else args.checkpoint
    print(format_table(result, str(source)))
    return 0


def cmd_record(args: argparse.Namespace) -> int:
    from agents.record import record

    frames = record(
        args.checkpoint,
        args.out,
        seed=args.seed,
        max_steps=args.max_steps,
        stochastic=args.stochastic,
        env_id=args.env,
    )
    print(f"wrote {frames} frames to {args.out}")
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    from agents.plot import plot_runs

    print(f"wrote {plot_runs(args.runs, args.out, args.smooth)}")
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    """The README main job: the shipped walker's table and video, then a new short run's."""
    from agents.checkpoint import pretrained_names
    from agents.config import get_preset
    from agents.evaluate import evaluate, format_table
    from agents.record import record
    from agents.train import train
    from agents.vecenv import check_env_id

    check_env_id(args.env)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cfg = get_preset(args.preset)
    cfg = cfg.replace(
        algo=args.algo or cfg.algo, env_id=args.env, total_steps=args.steps, seed=args.seed
    )
    # The shipped walkers learned normal courses on PlanarBiped-v0; they play the demo's env.
    if cfg.algo in pretrained_names() and args.env.startswith("PlanarBiped-"):
        shipped = evaluate(cfg.algo, args.episodes, env_id=args.env)
        print(format_table(shipped, f"shipped policy {cfg.algo}"))
        video = out / f"{cfg.algo}_shipped.mp4"
        frames = record(cfg.algo, video, seed=args.seed, env_id=args.env)
        print(f"wrote {frames} frames to {video}\n")
    resume = (out / "checkpoint.pt").exists()
    train(cfg, out, resume=resume, progress=sys.stderr.isatty())
    print(format_table(evaluate(out, args.episodes), str(out)))
    video = args.video or str(out / "walk.mp4")
    print(f"wrote {record(out, video, seed=args.seed)} frames to {video}")
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    """Run or resume a sweep; 1 if a trial errored, 130 if trials are left to run."""
    from agents.sweep.run import run_sweep

    try:
        result = run_sweep(
            args.spec,
            args.out,
            address=args.address,
            num_cpus=args.num_cpus,
            verbose=args.verbose,
        )
    except KeyboardInterrupt:
        print("interrupted; run the same sweep command again to resume", file=sys.stderr)
        return 130
    if result.count("error"):
        return 1
    return 0 if result.complete else 130


def cmd_export(args: argparse.Namespace) -> int:
    from agents.checkpoint import PRETRAINED_DIR, export_policy

    if not args.name.replace("-", "").replace("_", "").isalnum():
        raise UsageError(f"policy names are letters, digits, - and _; got {args.name!r}")
    out = export_policy(args.checkpoint, PRETRAINED_DIR / f"{args.name}.pt")
    print(f"wrote {out} ({out.stat().st_size // 1024} KiB); load it by name: {args.name}")
    return 0


COMMANDS = {
    "export": cmd_export,
    "train": cmd_train,
    "evaluate": cmd_evaluate,
    "record": cmd_record,
    "plot": cmd_plot,
    "demo": cmd_demo,
    "sweep": cmd_sweep,
}


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; returns the exit status (argparse errors exit 2 by themselves)."""
    args = build_parser().parse_args(argv)
    try:
        return COMMANDS[args.command](args)
    except AgentsError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2 if isinstance(exc, UsageError) else 1
    except OSError as exc:  # unwritable --out and the like
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(
            "interrupted; `train --resume RUN` continues from the last checkpoint", file=sys.stderr
        )
        return 130
