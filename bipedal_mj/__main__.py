"""Command line: ``python -m bipedal_mj record|compare``.

``record --out walk.mp4 [--seed 0] [--policy heuristic]`` records one episode;
``compare [--episodes N] [--out report/]`` writes the Box2D comparison report.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bipedal_mj", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    rec = sub.add_parser("record", help="record one episode to MP4, offscreen")
    rec.add_argument("--out", default="walk.mp4", help="MP4 path (default: walk.mp4)")
    rec.add_argument("--seed", type=int, default=0)
    rec.add_argument("--env", default="PlanarBiped-v0", help="env id (default: PlanarBiped-v0)")
    rec.add_argument(
        "--policy",
        choices=["heuristic", "random"],
        default="heuristic",
        help="Box2D's hand-written walker (default) or uniform random actions",
    )
    rec.add_argument("--max-steps", type=int, default=None, help="stop after this many steps")
    cmp_ = sub.add_parser("compare", help="report PlanarBiped-v0 against Box2D's walker")
    cmp_.add_argument("--episodes", type=int, default=20, help="seeds per controller (20)")
    cmp_.add_argument("--out", default="report", help="report directory (default: report/)")
    cmp_.add_argument(
        "--learning-steps", type=int, default=50_000, help="PPO steps per run; 0 skips training"
    )
    cmp_.add_argument("--learning-seeds", type=int, default=2, help="PPO seeds per env (2)")
    cmp_.add_argument(
        "--heuristic-seeds",
        type=int,
        default=100,
        help="seeds of the heuristic walker's second, larger check (100; 0 skips it)",
    )
    args = parser.parse_args(argv)
    if args.command == "compare":
        return _compare(parser, args)

    from bipedal_mj.record import record_video

    policy = None
    if args.policy == "heuristic":
        from bipedal_mj.heuristic import HeuristicWalker

        policy = HeuristicWalker()
    try:
        frames = record_video(
            args.out, policy, env_id=args.env, seed=args.seed, max_steps=args.max_steps
        )
    except (ValueError, FileNotFoundError) as err:
        parser.error(str(err))
    except Exception as err:  # unknown env ids and the like, from Gymnasium
        if type(err).__module__.startswith("gymnasium"):
            parser.error(str(err))
        raise
    print(f"wrote {args.out}: {frames} frames")
    return 0


def _compare(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    from bipedal_mj.compare.common import BOX2D_MISSING, box2d_available
    from bipedal_mj.compare.report import CompareOptions, build_report, format_summary

    if args.episodes < 1 or args.learning_steps < 0 or args.learning_seeds < 1:
        parser.error("--episodes and --learning-seeds must be >= 1, --learning-steps >= 0")
    if args.heuristic_seeds < 0:
        parser.error("--heuristic-seeds must be >= 0")
    if not box2d_available():
        parser.error(BOX2D_MISSING)
    opts = CompareOptions(
        out=Path(args.out),
        episodes=args.episodes,
        learning_steps=args.learning_steps,
        learning_seeds=args.learning_seeds,
        heuristic_seeds=args.heuristic_seeds,
    )
    path, summary = build_report(opts)
    print(format_summary(summary))
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
