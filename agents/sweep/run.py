"""`python -m agents sweep SPEC.yaml`: hyperparameter sweeps on Ray Tune.

Each trial is an ordinary ``agents.train.train`` run with its own run folder (config.json,
checkpoint.pt, episodes.csv, updates.csv, TensorBoard logs), so ``evaluate``, ``record``,
``plot`` and ``train --resume`` work on it as on any run.  A sweep folder ``OUT`` holds::

    OUT/spec.json          the validated spec (a resume must use the same one)
    OUT/spec.yaml          the spec file as given
    OUT/tune/              Ray Tune's experiment (its state is what a resume restores)
    OUT/runs/TRIAL/        one run folder per trial (with validation.json where the spec
                           asks for validation episodes)
    OUT/summary.csv        one row per trial (see agents.sweep.summary)
    OUT/groups.csv         trials that differ only in seed, aggregated (if there are such)
    OUT/curves.png         all trials' learning curves

Where it runs: without ``address`` on a local Ray started for the sweep (``num_cpus``
defaults to the cores this process may use) and shut down after it; with ``address``
(``auto``, ``HOST:PORT`` or ``ray://HOST:PORT``) it joins that cluster.  On a cluster every
node needs this project installed, and ``OUT`` must be a path that all nodes (and this
machine) share, since trials write their run folders there.  A cluster started with Ray
2.60's ``ray start`` uses token authentication: set ``RAY_AUTH_MODE=token`` here, with the
cluster's token in ``~/.ray/auth_token`` or ``RAY_AUTH_TOKEN``.  (Joining ``HOST:PORT`` is
tested against a local ``ray start --head``; ``ray://`` client mode is not.)

Resources: each trial reserves ``cpus_per_trial`` Ray CPUs (default: its ``torch_threads``, or
1 where the threads are left to the machine, 0; Ray sets ``OMP_NUM_THREADS`` to them, which a
trial's picked threads follow, ``agents.threads``),
so Ray never runs more trials at once than the CPUs allow; ``max_concurrent`` caps further.

Resume: running the same spec with the same ``OUT`` again continues the sweep with
``Tuner.restore``: finished (and early-stopped) trials are kept as they are, unfinished and
errored ones go on from their own last ``checkpoint.pt`` (or start again if they had none).

Early stopping (``scheduler`` in the spec): ASHA or the median stopping rule on a metric
each trial reports after every update (default ``return_mean_100``, the mean return of the
last 100 episodes), with env steps (``global_step``) as the time axis.
"""

from __future__ import annotations

import json
import re
import shutil
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from agents.checkpoint import CHECKPOINT_NAME
from agents.config import SPLIT_SEEDS, Config
from agents.errors import UsageError
from agents.sweep.spec import INSTALL_HINT, REPORTED_METRICS, Search, SweepSpec, load_spec
from agents.sweep.summary import (
    VALIDATION_JSON,
    SweepResult,
    TrialRecord,
    format_value,
    run_steps,
    summarize,
)
from agents.sweep.values import coerce_field
from agents.threads import affinity_cpus

TUNE_DIR = "tune"
RUNS_DIR = "runs"
SPEC_JSON = "spec.json"
_UNSAFE = re.compile(r"[^A-Za-z0-9=._+-]")


def import_ray() -> tuple[Any, Any]:
    """``(ray, ray.tune)``, or UsageError saying how to install them."""
    try:
        import ray
        from ray import tune
    except ImportError:
        raise UsageError(
            f"sweeps run on Ray Tune, which is not installed; {INSTALL_HINT}"
        ) from None
    return ray, tune


def trial_name(trial_id: str, params: dict[str, Any]) -> str:
    """Folder name of a trial: its Tune id plus its searched values by name, e.g.
    ``a1b2c_00003_gamma=0.99_seed=1`` (deterministic, so a resumed trial finds its run)."""
    parts = [trial_id] + [f"{k}={format_value(params[k])}" for k in sorted(params)]
    return _UNSAFE.sub("_", "_".join(parts))[:150]


def _trial_dirname(trial: Any) -> str:
    return trial_name(trial.trial_id, trial.config)


def trial_config(base: dict[str, Any], params: dict[str, Any]) -> Config:
    """The base config (``Config.to_dict()``) with a trial's searched values, validated."""
    changes = {k: coerce_field(k, v, f"trial {k}") for k, v in params.items()}
    return Config.from_dict(base).replace(**changes).validate()


def run_trial(
    params: dict[str, Any], base: dict[str, Any], runs_dir: str, validation_episodes: int = 0
) -> None:
    """Tune function trainable: one ordinary training run, reporting after every update.

    Runs in a Ray worker.  A trial that Tune restarts (resumed sweep, crashed worker) goes
    on from its own ``checkpoint.pt``; one without a checkpoint starts again from scratch.
    With ``validation_episodes`` the finished walker then plays that many deterministic
    validation episodes, written to the run's ``validation.json`` (once: a restarted trial
    that has it does not play them again).
    """
    from ray import tune

    from agents.evaluate import evaluate
    from agents.train import train

    cfg = trial_config(base, params)
    run_dir = Path(runs_dir) / trial_name(tune.get_context().get_trial_id(), params)
    resume = (run_dir / CHECKPOINT_NAME).exists()
    if not resume and run_dir.exists():
        shutil.rmtree(run_dir)  # an attempt that died before its first checkpoint

    last: dict[str, Any] = {}

    def report(row: dict[str, Any]) -> None:
        metrics = {k: row[k] for k in REPORTED_METRICS if k in row}
        metrics["return_mean_100"] = row["recent_mean_return"]
        if row["update"] >= cfg.num_updates:
            # The last update: report once train() has written its final checkpoint, since
            # Tune may stop the trial at any report (a scheduler's max_t or last rung).
            last.update(metrics)
        else:
            tune.report(metrics)

    train(cfg, run_dir, resume=resume, progress=False, on_update=report)
    if validation_episodes and not (run_dir / VALIDATION_JSON).exists():
        partial = run_dir / f"{VALIDATION_JSON}.partial"  # a killed evaluation leaves no file
        evaluate(run_dir, validation_episodes, seed=SPLIT_SEEDS["validation"], json_out=partial)
        partial.replace(run_dir / VALIDATION_JSON)
    if last:
        tune.report(last)


def _domain(tune: Any, search: Search) -> Any:
    values = [list(v) if isinstance(v, tuple) else v for v in search.values]
    if search.kind == "grid":
        return tune.grid_search(values)
    if search.kind == "choice":
        return tune.choice(values)
    if search.kind == "uniform":
        return tune.uniform(*values)
    return tune.loguniform(*values)


def _scheduler(spec: SweepSpec) -> Any:
    s = spec.scheduler
    if s is None:
        return None
    from ray.tune.schedulers import ASHAScheduler, MedianStoppingRule

    if s.type == "asha":
        return ASHAScheduler(
            time_attr="global_step",
            metric=s.metric,
            mode=s.mode,
            max_t=spec.max_total_steps,
            grace_period=s.grace_period,
            reduction_factor=s.reduction_factor,
        )
    return MedianStoppingRule(
        time_attr="global_step",
        metric=s.metric,
        mode=s.mode,
        grace_period=s.grace_period,
        min_samples_required=s.min_samples_required,
    )


def _spec_differences(saved: dict[str, Any], new: dict[str, Any]) -> list[str]:
    return sorted(k for k in set(saved) | set(new) if saved.get(k) != new.get(k))


def _prepare_out_dir(spec: SweepSpec, out_dir: Path, tune: Any, spec_text: str | None) -> bool:
    """Check ``out_dir`` and record the spec there; True if it holds a sweep to resume."""
    saved_path = out_dir / SPEC_JSON
    if tune.Tuner.can_restore(str(out_dir / TUNE_DIR)):
        saved = json.loads(saved_path.read_text()) if saved_path.exists() else None
        if saved is None:
            raise UsageError(f"{out_dir} holds a Tune experiment but no {SPEC_JSON}")
        diff = _spec_differences(saved, spec.to_dict())
        if diff:
            raise UsageError(
                f"{out_dir} holds a sweep from another spec (differs in: {', '.join(diff)}); "
                f"a sweep resumes only with its own spec ({saved_path}); choose another --out"
            )
        return True
    runs = out_dir / RUNS_DIR
    if runs.is_dir() and any(runs.iterdir()):
        raise UsageError(
            f"{out_dir} holds trial runs but no restorable Tune state; "
            "delete it or choose another --out"
        )
    out_dir.mkdir(parents=True, exist_ok=True)
    saved_path.write_text(json.dumps(spec.to_dict(), indent=2) + "\n")
    if spec_text is not None:
        (out_dir / "spec.yaml").write_text(spec_text)
    return False


def _init_ray(
    ray: Any,
    spec: SweepSpec,
    address: str | None,
    num_cpus: int | None,
    init_kwargs: dict[str, Any],
    log: Callable[[str], None],
) -> bool:
    """Start or join Ray unless it is already up; True if this call started it."""
    if ray.is_initialized():
        return False
    if address is not None:
        if num_cpus is not None:
            raise UsageError("--num-cpus is for the local Ray; a cluster has its own CPUs")
        ray.init(address=address, **init_kwargs)
        cpus = ray.cluster_resources().get("CPU", 0)
        log(f"joined the Ray cluster at {address} ({cpus:g} CPUs now)")
        if cpus < spec.cpus_per_trial:
            log(
                f"warning: the cluster has {cpus:g} CPUs, a trial needs {spec.cpus_per_trial}; "
                "trials wait until nodes with enough CPUs join"
            )
        return True
    cpus = num_cpus if num_cpus is not None else affinity_cpus()
    if cpus < spec.cpus_per_trial:
        raise UsageError(
            f"resources.cpus_per_trial is {spec.cpus_per_trial} but the local Ray has {cpus} "
            "CPUs; no trial could start"
        )
    init_kwargs = {"include_dashboard": False, **init_kwargs}
    ray.init(address="local", num_cpus=cpus, **init_kwargs)
    return True


def _records(tune: Any, spec: SweepSpec, out_dir: Path) -> list[TrialRecord]:
    analysis = tune.ExperimentAnalysis(str(out_dir / TUNE_DIR))
    records = []
    base = spec.base.to_dict()
    for trial in sorted(analysis.trials, key=lambda t: t.trial_id):
        params = {k: trial.config[k] for k in spec.search if k in trial.config}
        cfg = trial_config(base, params)
        run_dir = out_dir / RUNS_DIR / trial_name(trial.trial_id, params)
        total = cfg.num_updates * cfg.batch_size
        steps = run_steps(run_dir)
        if trial.status == "ERROR":
            status = "error"
        elif trial.status == "TERMINATED":
            status = "done" if steps >= total else "stopped early"
        else:
            status = "unfinished"
        records.append(TrialRecord(trial.trial_id, status, params, run_dir, total))
    return records


def run_sweep(
    spec: SweepSpec | str | Path,
    out: str | Path | None = None,
    *,
    address: str | None = None,
    num_cpus: int | None = None,
    ray_init_kwargs: dict[str, Any] | None = None,
    callbacks: Sequence[Any] = (),
    verbose: int = 1,
    log: Callable[[str], None] = print,
) -> SweepResult:
    """Run (or resume) a sweep; return its summary.

    ``spec`` is a SweepSpec or a YAML path (validated before Ray is touched); ``out``
    defaults to ``sweeps/NAME``.  If Ray is already initialized in this process it is used
    as it is (and left running); otherwise a local Ray with ``num_cpus`` CPUs is started, or
    the cluster at ``address`` joined, and shut down at the end.  ``callbacks`` are extra
    ``ray.tune.Callback`` objects; ``verbose`` is Tune's verbosity (0-2).
    """
    spec_text = None
    if not isinstance(spec, SweepSpec):
        spec_text = Path(spec).read_text() if Path(spec).is_file() else None
        spec = load_spec(spec)
    out_dir = Path(out if out is not None else Path("sweeps") / spec.name).resolve()
    ray, tune = import_ray()
    resuming = _prepare_out_dir(spec, out_dir, tune, spec_text)
    started = _init_ray(ray, spec, address, num_cpus, dict(ray_init_kwargs or {}), log)
    try:
        runs_dir = out_dir / RUNS_DIR
        runs_dir.mkdir(parents=True, exist_ok=True)
        trainable = tune.with_resources(
            tune.with_parameters(
                run_trial,
                base=spec.base.to_dict(),
                runs_dir=str(runs_dir),
                validation_episodes=spec.validation.episodes if spec.validation else 0,
            ),
            {"cpu": spec.cpus_per_trial},
        )
        if resuming:
            log(f"resuming the sweep in {out_dir}")
            tuner = tune.Tuner.restore(
                str(out_dir / TUNE_DIR), trainable, resume_unfinished=True, resume_errored=True
            )
        else:
            log(
                f"sweep {spec.name}: {spec.num_trials} trials of up to {spec.max_total_steps} "
                f"steps, {spec.cpus_per_trial} CPU(s) each, in {out_dir}"
            )
            from ray.tune.search import BasicVariantGenerator

            tuner = tune.Tuner(
                trainable,
                param_space={k: _domain(tune, s) for k, s in spec.search.items()},
                tune_config=tune.TuneConfig(
                    num_samples=spec.num_samples,
                    # (Tune ignores max_concurrent_trials for a generator instance.)
                    search_alg=BasicVariantGenerator(
                        max_concurrent=spec.max_concurrent or 0, random_state=spec.search_seed
                    ),
                    scheduler=_scheduler(spec),
                    trial_dirname_creator=_trial_dirname,
                ),
                run_config=tune.RunConfig(
                    name=TUNE_DIR,
                    storage_path=str(out_dir),
                    verbose=verbose,
                    failure_config=tune.FailureConfig(max_failures=0),
                    callbacks=list(callbacks),
                ),
            )
        tuner.fit()
        records = _records(tune, spec, out_dir)
    finally:
        if started:
            ray.shutdown()
    result = summarize(spec, out_dir, records, log, out_dir / RUNS_DIR)
    if not result.complete:
        log(
            f"{result.finished} of {spec.num_trials} trials finished "
            f"({result.count('unfinished')} unfinished, {result.count('error')} errored, "
            f"{spec.num_trials - len(records)} not started; Tune's logs in {out_dir / TUNE_DIR}); "
            "run the same command again to resume"
        )
    return result
