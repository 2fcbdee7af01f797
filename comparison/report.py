"""``python -m comparison``: runs every section on both envs and writes the report."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from bipedal_mj.registration import V2_ID
from comparison import (
    controllers,
    differences,
    dynamics,
    hardcore,
    learning,
    lidar,
    spaces,
    speed,
    stats,
    versions,
)
from comparison.common import (
    BOX2D_MISSING,
    ENV_IDS,
    HEURISTIC_TEST_SEEDS,
    box2d_available,
    md_table,
)

SECTIONS = (
    "1. Spaces and observations",
    "2. Controllers",
    "3. Dynamics",
    "4. Learning",
    "5. Speed",
    "6. Known differences",
    "7. Hardcore",
    "8. PlanarBiped-v2",
)


@dataclass
class CompareOptions:
    """What the command runs; the defaults are the command line's."""

    out: Path = Path("report")
    episodes: int = 20
    first_seed: int = 0
    dynamics_seeds: int = 4
    dynamics_steps: int = 100
    learning_steps: int = 50_000
    learning_seeds: int = 2
    eval_episodes: int = 10
    speed_steps: int = 3000
    heuristic_seeds: int = 100  # the heuristic's second, larger check (0: none) ...
    heuristic_first_seed: int = HEURISTIC_TEST_SEEDS.start  # ... on seeds nothing was chosen on
    hardcore_seeds: int = 8  # hardcore courses for section 7 (0: skip it)
    controllers: tuple[str, ...] = field(default=controllers.CONTROLLERS)


def build_report(
    opts: CompareOptions, log: Callable[[str], None] = print
) -> tuple[Path, list[list[str]]]:
    """Run every section, write ``opts.out/report.md`` and its charts; return the path and
    the summary rows (quantity, Box2D, MuJoCo, verdict)."""
    if not box2d_available():
        raise RuntimeError(BOX2D_MISSING)
    out = Path(opts.out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    seeds = list(range(opts.first_seed, opts.first_seed + opts.episodes))

    log(f"2. controllers, {len(seeds)} seeds")
    results = controllers.run_controllers(seeds, opts.controllers, log=log)
    heuristic = "heuristic" in opts.controllers
    fresh = controllers.box2d_in_fresh_envs(seeds) if heuristic else None
    many = decided = many_fresh = None
    if heuristic and opts.heuristic_seeds:
        log(f"  heuristic on both over {opts.heuristic_seeds} seeds")
        first = opts.heuristic_first_seed
        many_seeds = list(range(first, first + opts.heuristic_seeds))
        many = controllers.run_controllers(many_seeds, ("heuristic",), log=lambda _: None)
        many_fresh = controllers.box2d_in_fresh_envs(many_seeds)
        decided = _decide(many, many_fresh)
    text2, checks = controllers.section(results, fresh, many)
    if decided is not None:
        text2 += "\n\n" + decided[0]
    log("1. spaces and observations")
    text1, sp = spaces.section(results)
    lidar_text, lidar_checks = lidar.section(list(range(opts.first_seed, opts.first_seed + 8)))
    text1 += "\n\n" + lidar_text
    log("3. dynamics")
    dyn_seeds = list(range(opts.first_seed, opts.first_seed + opts.dynamics_seeds))
    text3, dyn = dynamics.section(dyn_seeds, opts.dynamics_steps, out)
    log("4. learning")
    learn_seeds = list(range(opts.learning_seeds))
    text4, learn = learning.section(
        opts.learning_steps, learn_seeds, out, eval_episodes=opts.eval_episodes, log=log
    )
    log("5. speed")
    text5, spd = speed.section(opts.speed_steps)
    text6 = differences.section(sp, checks, dyn, spd)
    hard = None
    if opts.hardcore_seeds:
        log(f"7. hardcore, {opts.hardcore_seeds} seeds")
        hard_seeds = list(range(opts.first_seed, opts.first_seed + opts.hardcore_seeds))
        text7, hard = hardcore.section(hard_seeds, hard_seeds)
    else:
        text7 = "Skipped (`--hardcore-seeds 0`)."
    v2 = None
    if many is not None and many_fresh is not None:
        log("8. PlanarBiped-v2")
        text8, v2 = versions.section(
            many_fresh, many.get("heuristic", ENV_IDS[1]), many.seeds, dyn_seeds
        )
    else:
        text8 = "Skipped (needs the heuristic over `--heuristic-seeds`)."

    summary = _summary(sp, checks, dyn, learn, spd, many, lidar_checks, hard, decided, v2)
    body = [
        "# PlanarBiped-v1 (MuJoCo) against BipedalWalker-v3 (Box2D)",
        "",
        f"Written by `python -m comparison --episodes {opts.episodes} "
        f"--learning-steps {opts.learning_steps} --learning-seeds {opts.learning_seeds} "
        f"--heuristic-seeds {opts.heuristic_seeds} --heuristic-first-seed "
        f"{opts.heuristic_first_seed} --hardcore-seeds {opts.hardcore_seeds}` in "
        f"{time.perf_counter() - start:.0f} s. Every measured number below comes from this run; "
        "the last section's fit figures are read from the fit's own result file, and its "
        "'why' column is the project's explanation, not a measurement.",
        "",
        "## Summary",
        "",
        md_table(["quantity", "Box2D", "MuJoCo", "verdict"], summary),
    ]
    texts = (text1, text2, text3, text4, text5, text6, text7, text8)
    for title, text in zip(SECTIONS, texts, strict=True):
        body += ["", f"## {title}", "", text]
    path = out / "report.md"
    path.write_text("\n".join(body) + "\n")
    return path, summary


def _summary(
    sp: dict,
    checks: list,
    dyn: dict,
    learn: dict,
    spd: dict,
    many: controllers.ControllerResults | None = None,
    lidar_checks: tuple[lidar.LidarAgreement, ...] | list[lidar.LidarAgreement] = (),
    hard: dict | None = None,
    decided: tuple[str, list[stats.Comparison]] | None = None,
    v2: dict | None = None,
) -> list[list[str]]:
    rows = [
        ["declared spaces", "", "", "identical" if sp["identical"] else "DIFFER"],
        [
            "observation indices that agree",
            "",
            "",
            f"{sum(sp['agree'])} / {len(sp['agree'])}",
        ],
    ]
    for c in lidar_checks:
        course = "hardcore" if c.hardcore else "normal"
        within = f"{c.within} / {c.positions} points within {lidar.TOLERANCE:g}"
        rows.append([f"lidar against Box2D's RayCast, {course} courses", "", "", within])
    for ch in checks:
        rows.append(
            [
                f"heuristic {ch.what}",
                f"{ch.box2d.mean:.2f} ± {ch.box2d.std:.2f}",
                f"{ch.mujoco.mean:.2f} ± {ch.mujoco.std:.2f}",
                "within Box2D's spread" if ch.ok else "OUTSIDE Box2D's spread",
            ]
        )
    if many is not None:
        wide = controllers.heuristic_checks(many)
        verdict = ", ".join(f"{c.what} {'within' if c.ok else 'OUTSIDE'}" for c in wide)
        seeds = f"seeds {many.seeds[0]}-{many.seeds[-1]}"
        rows.append([f"heuristic over {seeds}", "", "", verdict])
    for c in decided[1] if decided is not None else ():
        digits = 2 if c.what in ("fall rate", "speed (m/s)") else 1
        rows.append(
            [
                f"heuristic {c.what}, {seeds} (Box2D fresh per seed)",
                c.box2d.fmt(digits),
                c.mujoco.fmt(digits),
                f"{c.statistic} {c.value:+.2f}: "
                + ("no difference shown" if c.ok else "**DIFFERS**"),
            ]
        )
    parts = dyn["partings"]
    late = [k for k, (step, _) in parts.items() if step is None or step > dynamics.ONE_SECOND]
    rows.append(
        [
            "open-loop sequences close for the first second",
            "",
            "",
            f"{len(late)} / {len(parts)} (median parting step > 50)",
        ]
    )
    hold = dyn["gaps"].get("hold", {})
    rows.append(
        ["hold: RMS hull-height gap, 1 s", "", "", f"{hold.get('hull_height', float('nan')):.4f}"]
    )
    if learn:
        ids = list(learn)
        rows.append(
            [
                "PPO: final evaluation on own env",
                f"{learn[ids[0]]['eval_own']:.1f}",
                f"{learn[ids[1]]['eval_own']:.1f}",
                "",
            ]
        )
    if spd:
        ids = list(spd)
        rows.append(
            [
                "steps/s, single env",
                f"{spd[ids[0]]['single']:.0f}",
                f"{spd[ids[1]]['single']:.0f}",
                f"{spd[ids[1]]['single'] / spd[ids[0]]['single']:.2f}x",
            ]
        )
    if hard is not None:
        geo = hard["geometry"]
        worst = max(geo.ground, geo.boxes, geo.tiles)
        rows.append(["hardcore: largest fixture vertex gap", "", "", f"{worst:.1e}"])
        for what in ("return", "fall", "distance"):
            b, m = hard["heuristic"]["Box2D"][what], hard["heuristic"]["MuJoCo"][what]
            rows.append([f"hardcore heuristic {what}", b.fmt(2), m.fmt(2), ""])
    if v2 is not None:
        against = v2["against"][V2_ID]
        verdict = ", ".join(
            f"{c.what} {'z' if 'z' in c.statistic else 't'} {c.value:+.2f}" for c in against
        )
        span = f"seeds {v2['seeds'][0]}-{v2['seeds'][-1]}"
        rows.append([f"PlanarBiped-v2: heuristic against Box2D, {span}", "", "", verdict])
        (v1_at, v1_else, _), (v2_at, v2_else, _) = v2["landing"].values()
        rows.append(
            [
                "one-step knee-speed error at landings / elsewhere (rad/s): v1, v2",
                "",
                "",
                f"{v1_at:.2f} / {v1_else:.2f}, {v2_at:.2f} / {v2_else:.2f}",
            ]
        )
    return rows


def _decide(
    many: controllers.ControllerResults, box2d_fresh: list[controllers.Episode]
) -> tuple[str, list[stats.Comparison]]:
    """The tests that decide, over ``many``'s seeds: MuJoCo against Box2D in a fresh env per
    seed, and beside it against Box2D's seeds played in a row in one env."""
    ours = many.get("heuristic", ENV_IDS[1])
    in_a_row = many.get("heuristic", ENV_IDS[0])
    decided = stats.compare_episodes(box2d_fresh, ours)
    history = stats.compare_episodes(in_a_row, ours)
    itself = stats.compare_episodes(box2d_fresh, in_a_row)
    seeds = many.seeds
    text = "\n".join(
        [
            f"**Statistics that decide** (seeds {seeds[0]}-{seeds[-1]}, {len(seeds)} episodes "
            "per env): Box2D's heuristic walker in a newly made env per seed (its outcome "
            "depends on what its world simulated before), against PlanarBiped-v1; Welch's t for "
            "return, distance and speed, the pooled two-proportion z for the fall rate, "
            f"MuJoCo minus Box2D. |value| <= {stats.THRESHOLD:g} (about the 95 % level): no "
            "difference shown, not the same. The last two columns: the same test against "
            "Box2D's seeds played one after another in one env, and that Box2D against the "
            "fresh one, the size of difference Box2D's own history makes.",
            "",
            stats.table(decided, history, itself),
        ]
    )
    return text, decided


def format_summary(rows: list[list[str]]) -> str:
    """The summary as aligned plain text for the terminal."""
    header = ["quantity", "Box2D", "MuJoCo", "verdict"]
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(4)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(header, widths, strict=True))]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
    return "\n".join(lines)
