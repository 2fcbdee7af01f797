"""Section 8: PlanarBiped-v2 (Box2D's landing) beside PlanarBiped-v1 and Box2D.

The same two measurements for both ids: Gymnasium's heuristic walker over the report's test
seeds against Box2D in a fresh env per seed (the statistics that decide), and the one-step
errors from Box2D's states of its heuristic walk, with the landing leg's knee speed apart.
"""

from __future__ import annotations

from comparison import stats
from comparison.common import md_table
from comparison.controllers import Episode, heuristic_episodes
from comparison.model_fit import TransitionResidual, landing_summary, record_box2d_runs


def one_step_landing(seeds: list[int], steps: int = 600) -> dict[str, tuple[float, ...]]:
    """Per id: (knee-speed RMS error at landings, elsewhere, all 14 quantities' mean squared
    scaled error), one step from each of Box2D's states of its heuristic walk on ``seeds``."""
    from bipedal_mj.registration import DEFAULT_ID, V2_ID, V2_KWARGS

    runs = record_box2d_runs(("heuristic",), seeds, steps)
    out = {}
    for env_id, kwargs in ((DEFAULT_ID, {}), (V2_ID, V2_KWARGS)):
        residual = TransitionResidual(runs, horizon=1, stride=1, **kwargs)
        out[env_id] = landing_summary(residual.errors_in_units()[:, 0], runs)
        residual.env.close()
    return out


def section(
    box2d: list[Episode], v1: list[Episode], seeds: list[int], one_step_seeds: list[int]
) -> tuple[str, dict]:
    """Markdown of the section and its measurements: v2's heuristic walks over ``seeds``
    (``box2d`` and ``v1`` are the report's own over the same seeds) and both ids' one-step
    landing errors on ``one_step_seeds``."""
    from bipedal_mj.registration import DEFAULT_ID, V2_ID

    v2 = heuristic_episodes(V2_ID, seeds)
    against = {
        DEFAULT_ID: stats.compare_episodes(box2d, v1),
        V2_ID: stats.compare_episodes(box2d, v2),
    }
    rows = []
    for k, c in enumerate(against[DEFAULT_ID]):
        digits = 2 if c.what in ("fall rate", "speed (m/s)") else 1
        cells = [c.what, c.box2d.fmt(digits)]
        for env_id in against:
            other = against[env_id][k]
            cells.append(f"{other.mujoco.fmt(digits)} ({other.statistic} {other.value:+.2f})")
        rows.append(cells)
    landing = one_step_landing(one_step_seeds)
    one_step = [
        [env_id, f"{at:.3f}", f"{elsewhere:.3f}", f"{at / elsewhere:.2f}", f"{all14:.3f}"]
        for env_id, (at, elsewhere, all14) in landing.items()
    ]
    text = "\n".join(
        [
            f"PlanarBiped-v2 is v1 with Box2D's landing (`toi_landing=True`: knees that can come "
            "apart, a landing lower leg stopped by its contact alone); v1 stays the default "
            "(`docs/versions.md` says why). Gymnasium's heuristic walker over seeds "
            f"{seeds[0]}-{seeds[-1]} against Box2D in a fresh env per seed, MuJoCo minus Box2D "
            f"(|value| <= {stats.THRESHOLD:g}: no difference shown):",
            "",
            md_table(["quantity", "Box2D", DEFAULT_ID, V2_ID], rows),
            "",
            f"One step from each of Box2D's states of its heuristic walk on seeds "
            f"{one_step_seeds[0]}-{one_step_seeds[-1]}, RMS error of the lower legs' knee speed "
            "(rad/s) at their landings and elsewhere, and the mean squared scaled error of all "
            "14 quantities:",
            "",
            md_table(["id", "at landings", "elsewhere", "ratio", "all 14"], one_step),
            "",
            "How both compare with Box2D's own walker when Box2D's 0.02 s step is split into "
            "substeps is measured by `python -m comparison.studies.box2d_steps` (not run here; "
            "its logs and tables: `docs/versions.md`).",
        ]
    )
    return text, {"against": against, "landing": landing, "seeds": seeds}
