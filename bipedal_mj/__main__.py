"""Command line: ``python -m bipedal_mj record --out walk.mp4 [--seed 0] [--policy heuristic]``
records one episode to MP4, offscreen. (The Box2D comparison is ``python -m comparison``.)
"""

from __future__ import annotations

import argparse
import sys

from bipedal_mj.registration import DEFAULT_ID


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bipedal_mj", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    rec = sub.add_parser("record", help="record one episode to MP4, offscreen")
    rec.add_argument("--out", default="walk.mp4", help="MP4 path (default: walk.mp4)")
    rec.add_argument("--seed", type=int, default=0)
    rec.add_argument("--env", default=DEFAULT_ID, help=f"env id (default: {DEFAULT_ID})")
    rec.add_argument(
        "--policy",
        choices=["heuristic", "random"],
        default="heuristic",
        help="Box2D's hand-written walker (default) or uniform random actions",
    )
    rec.add_argument("--max-steps", type=int, default=None, help="stop after this many steps")
    # The comparison imports the agents, which the env package must not; it has its own command.
    sub.add_parser("compare", help="moved: python -m comparison", add_help=False)
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["compare"]:
        return _fail("the comparison with Box2D is its own command now: python -m comparison")
    args = parser.parse_args(argv)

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
        return _fail(str(err))
    except Exception as err:  # unknown env ids and the like, from Gymnasium
        if type(err).__module__.startswith("gymnasium"):
            return _fail(str(err))
        raise
    print(f"wrote {args.out}: {frames} frames")
    return 0


def _fail(message: str) -> int:
    """Bad input: one line on stderr, exit status 2 (as argparse's own errors)."""
    print(f"error: {message}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
