"""Sweep specs: parse a YAML file and check every field and value against ``Config``.

Everything here runs before Ray is imported, so a bad spec fails with one clear
``UsageError`` before any trial starts.  A spec (see ``sweeps/*.yaml``)::

    name: gamma                 # optional; default: the file name without .yaml
    base:                       # the config every trial starts from
      preset: study             # a named preset (default study) ...
      total_steps: 3000000      # ... plus fixed Config fields
    search:                     # one entry per swept Config field
      gamma: {grid: [0.9, 0.95, 0.99, 0.999]}
      seed: {grid: [0, 1, 2]}
      actor_lr: {loguniform: [3.0e-5, 3.0e-4]}   # also: uniform: [lo, hi], choice: [...]
    num_samples: 1              # Tune semantics: the grid is repeated, random fields redrawn
    search_seed: 0              # seeds the random draws (reproducible trial list)
    scheduler:                  # optional early stopping of hopeless trials
      type: asha                # or median
      metric: return_mean_100   # reported after every update (see REPORTED_METRICS)
      grace_period: 500000      # env steps before a trial may be stopped
    resources:
      cpus_per_trial: 1         # Ray CPUs reserved per trial (>= torch_threads)
      max_concurrent: 2         # optional cap on trials running at once
    validation:                 # optional: each finished trial's walker plays deterministic
      episodes: 100             # validation episodes (never the test ones), and settings
      rank_by: worst            # that differ only in seed are ranked by their worst seed's
                                # average (or p20: the 20th percentile; or mean)

Numbers like ``1e-4`` are read as floats (YAML 1.2), not as strings as PyYAML's YAML 1.1
would.  ``grid`` and ``choice`` work for every field (lists for tuple fields such as
``actor_hidden``); ``uniform`` and ``loguniform`` only for float fields.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import re
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from agents.config import Config, check_preset, get_preset
from agents.errors import UsageError
from agents.run_log import UPDATE_FIELDS
from agents.sweep.values import (
    check_field_name,
    check_keys,
    coerce_field,
    float_value,
    int_value,
    suggest,
)

INSTALL_HINT = 'install the sweep extra: pip install -e ".[sweep]" (Ray Tune and PyYAML)'
SEARCH_KINDS = ("grid", "choice", "uniform", "loguniform")
SCHEDULERS = ("asha", "median")
TOP_LEVEL_KEYS = (
    "name", "base", "search", "num_samples", "search_seed", "scheduler", "resources", "validation"
)  # fmt: skip
RESOURCE_KEYS = ("cpus_per_trial", "max_concurrent")
VALIDATION_KEYS = ("episodes", "rank_by")
RANK_BY = ("worst", "p20", "mean")
SCHEDULER_KEYS = {
    "asha": ("type", "metric", "mode", "grace_period", "reduction_factor"),
    "median": ("type", "metric", "mode", "grace_period", "min_samples_required"),
}
# What each trial reports to Tune after every update (the time axis is ``global_step``).
# Reported to Tune after every update: the last 100 episodes' mean return and updates.csv's
# columns but the curiosity losses (NaN for plain PPO).
REPORTED_METRICS = ("return_mean_100",) + tuple(
    f for f in UPDATE_FIELDS if not f.startswith("icm_")
)
MAX_CHECKED_COMBINATIONS = 20_000
_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")


@dataclass(frozen=True)
class Search:
    """How one Config field is swept: ``kind`` in SEARCH_KINDS and its values / bounds."""

    kind: str
    values: tuple[Any, ...]

    @property
    def discrete(self) -> bool:
        """grid/choice (a list of values) rather than a continuous range."""
        return self.kind in ("grid", "choice")


@dataclass(frozen=True)
class SchedulerSpec:
    """Early stopping: ASHA or the median stopping rule on ``metric`` over env steps."""

    type: str
    metric: str = "return_mean_100"
    mode: str = "max"
    grace_period: int = 0
    reduction_factor: float = 3.0
    min_samples_required: int = 3


@dataclass(frozen=True)
class ValidationSpec:
    """Each finished trial's walker evaluated on ``episodes`` deterministic validation
    episodes; seeds of one setting ranked together by ``rank_by`` (one of RANK_BY) of their
    averages: robustness over seeds, not a lucky one."""

    episodes: int = 100
    rank_by: str = "worst"


@dataclass
class SweepSpec:
    """A validated sweep: base config, search space, sampling, scheduler and resources."""

    name: str
    preset: str
    fixed: dict[str, Any]
    search: dict[str, Search]
    num_samples: int = 1
    search_seed: int = 0
    scheduler: SchedulerSpec | None = None
    cpus_per_trial: int = 1
    max_concurrent: int | None = None
    validation: ValidationSpec | None = None
    base: Config = field(init=False)

    def __post_init__(self) -> None:
        self.base = get_preset(self.preset).replace(**self.fixed)

    @property
    def num_trials(self) -> int:
        """Trials Tune will run: ``num_samples`` x the size of the grid."""
        n = self.num_samples
        for s in self.search.values():
            if s.kind == "grid":
                n *= len(s.values)
        return n

    def values_of(self, name: str) -> tuple[Any, ...]:
        """The values (or range endpoints) field ``name`` takes over the sweep."""
        if name in self.search:
            return self.search[name].values
        return (getattr(self.base, name),)

    @property
    def max_total_steps(self) -> int:
        """Largest ``total_steps`` (rounded up to whole updates) any trial can have."""
        return max(
            math.ceil(steps / batch) * batch
            for steps in self.values_of("total_steps")
            for batch in self.values_of("batch_size")
        )

    def to_dict(self) -> dict[str, Any]:
        """Normalized, JSON-friendly form (saved with the sweep and compared on resume)."""
        return {
            "name": self.name,
            "base": {"preset": self.preset, **_jsonable(self.fixed)},
            "search": {k: {s.kind: _jsonable(list(s.values))} for k, s in self.search.items()},
            "num_samples": self.num_samples,
            "search_seed": self.search_seed,
            "scheduler": dataclasses.asdict(self.scheduler) if self.scheduler else None,
            "resources": {
                "cpus_per_trial": self.cpus_per_trial,
                "max_concurrent": self.max_concurrent,
            },
            # Only where given, so the specs saved by sweeps before it existed still match.
            **({"validation": dataclasses.asdict(self.validation)} if self.validation else {}),
        }


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    return value


def _yaml_loader() -> type:
    """A SafeLoader that reads ``1e-4`` as a float (YAML 1.2) instead of a string."""
    try:
        import yaml
    except ImportError:
        raise UsageError(f"reading a sweep spec needs PyYAML; {INSTALL_HINT}") from None

    class Loader(yaml.SafeLoader):
        pass

    Loader.add_implicit_resolver(
        "tag:yaml.org,2002:float",
        re.compile(
            r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
            |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
            |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
            |[-+]?\.(?:inf|Inf|INF)
            |\.(?:nan|NaN|NAN))$""",
            re.X,
        ),
        list("-+0123456789."),
    )
    return Loader


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a YAML spec file; UsageError naming the problem otherwise."""
    path = Path(path)
    if not path.is_file():
        raise UsageError(f"no sweep spec {path}")
    loader = _yaml_loader()
    import yaml

    try:
        raw = yaml.load(path.read_text(), Loader=loader)  # noqa: S506 -- a SafeLoader
    except yaml.YAMLError as exc:
        raise UsageError(f"{path} is not valid YAML: {exc}") from None
    return parse_spec(raw, default_name=path.stem)


def _parse_search(name: str, entry: Any) -> Search:
    where = f"search.{name}"
    if not isinstance(entry, dict) or len(entry) != 1:
        raise UsageError(
            f"spec {where}: give exactly one of {', '.join(SEARCH_KINDS)}, "
            f"e.g. {name}: {{grid: [...]}}; got {entry!r}"
        )
    ((kind, values),) = entry.items()
    if kind not in SEARCH_KINDS:
        raise UsageError(
            f"spec {where}: unknown search {kind!r}{suggest(str(kind), SEARCH_KINDS)}; "
            f"choose one of {', '.join(SEARCH_KINDS)}"
        )
    if not isinstance(values, list) or not values:
        raise UsageError(f"spec {where}.{kind}: expected a non-empty list, got {values!r}")
    if kind in ("grid", "choice"):
        coerced = tuple(coerce_field(name, v, f"{where}.{kind}[{i}]") for i, v in enumerate(values))
        return Search(kind, coerced)
    hint = typing.get_type_hints(Config)[name]
    if hint is not float:
        raise UsageError(
            f"spec {where}: {kind} needs a float field; {name} is {hint}, use grid or choice"
        )
    if len(values) != 2:
        raise UsageError(f"spec {where}.{kind}: expected [low, high], got {values!r}")
    lo, hi = (coerce_field(name, v, f"{where}.{kind}") for v in values)
    if not lo < hi:
        raise UsageError(f"spec {where}.{kind}: low must be < high, got [{lo}, {hi}]")
    if kind == "loguniform" and lo <= 0:
        raise UsageError(f"spec {where}.loguniform: bounds must be > 0, got [{lo}, {hi}]")
    return Search(kind, (lo, hi))


def _check_combinations(spec: SweepSpec) -> None:
    """Config.validate() for every trial the search can produce (ranges: both endpoints)."""
    keys = list(spec.search)
    sizes = [len(s.values) for s in spec.search.values()]
    if math.prod(sizes) <= MAX_CHECKED_COMBINATIONS:
        combos: typing.Iterable[dict[str, Any]] = (
            dict(zip(keys, c, strict=True))
            for c in itertools.product(*(spec.search[k].values for k in keys))
        )
    else:  # too many to enumerate: each field's values on their own
        combos = ({k: v} for k in keys for v in spec.search[k].values)
    for combo in combos:
        try:
            spec.base.replace(**combo).validate()
        except UsageError as exc:
            shown = ", ".join(f"{k}={v!r}" for k, v in combo.items())
            raise UsageError(f"spec: the trial with {shown or 'the base config'}: {exc}") from None


def _parse_scheduler(raw: Any, max_t: int) -> SchedulerSpec | None:
    if raw is None:
        return None
    if isinstance(raw, str):
        raw = {"type": raw}
    if not isinstance(raw, dict):
        raise UsageError(f"spec scheduler: expected asha, median or a mapping, got {raw!r}")
    kind = raw.get("type")
    if kind not in SCHEDULERS:
        raise UsageError(
            f"spec scheduler.type: expected one of {', '.join(SCHEDULERS)}, got {kind!r}"
        )
    check_keys(raw, SCHEDULER_KEYS[kind], "scheduler")
    metric = raw.get("metric", "return_mean_100")
    if metric not in REPORTED_METRICS:
        hint = suggest(str(metric), REPORTED_METRICS)
        raise UsageError(
            f"spec scheduler.metric: {metric!r} is not reported{hint}; "
            f"choose one of {', '.join(REPORTED_METRICS)}"
        )
    mode = raw.get("mode", "max")
    if mode not in ("max", "min"):
        raise UsageError(f"spec scheduler.mode: expected max or min, got {mode!r}")
    grace = int_value(raw.get("grace_period", max(max_t // 10, 1)), "scheduler.grace_period", 1)
    if grace >= max_t:
        raise UsageError(
            f"spec scheduler.grace_period ({grace} env steps) must be below the trials' "
            f"total_steps ({max_t}); no trial could be stopped early"
        )
    rf = float_value(raw.get("reduction_factor", 3.0), "scheduler.reduction_factor")
    if rf <= 1:
        raise UsageError(f"spec scheduler.reduction_factor must be > 1, got {rf}")
    min_samples = int_value(raw.get("min_samples_required", 3), "scheduler.min_samples_required", 1)
    return SchedulerSpec(kind, metric, mode, grace, rf, min_samples)


def parse_spec(raw: Any, default_name: str = "sweep") -> SweepSpec:
    """Validate a parsed spec (a dict, as from YAML) into a SweepSpec.

    Checks every key, every Config field name and every value (type, range, and
    ``Config.validate`` for every trial the search can produce) before anything runs.
    """
    if not isinstance(raw, dict):
        raise UsageError(f"spec: expected a mapping at the top level, got {type(raw).__name__}")
    check_keys(raw, TOP_LEVEL_KEYS, "top level")
    name = raw.get("name", default_name)
    if not isinstance(name, str) or not _NAME_RE.match(name):
        raise UsageError(f"spec name: letters, digits, '.', '_', '-' only, got {name!r}")

    base_raw = raw.get("base") or {}
    if not isinstance(base_raw, dict):
        raise UsageError(f"spec base: expected a mapping of Config fields, got {base_raw!r}")
    base_raw = dict(base_raw)
    preset = base_raw.pop("preset", "study")
    check_preset(preset, "spec base.preset")
    fixed = {}
    for key, value in base_raw.items():
        check_field_name(key, "base")
        if isinstance(value, dict):
            raise UsageError(
                f"spec base.{key}: base fields take one value; put searches under search:"
            )
        fixed[key] = coerce_field(key, value, f"base.{key}")

    search_raw = raw.get("search") or {}
    if not isinstance(search_raw, dict):
        raise UsageError(f"spec search: expected a mapping of Config fields, got {search_raw!r}")
    search = {}
    for key, entry in search_raw.items():
        check_field_name(key, "search")
        if key in fixed:
            raise UsageError(f"spec: {key} is both fixed in base and searched")
        search[key] = _parse_search(key, entry)

    num_samples = int_value(raw.get("num_samples", 1), "num_samples", 1)
    search_seed = int_value(raw.get("search_seed", 0), "search_seed", 0)

    res = raw.get("resources") or {}
    if not isinstance(res, dict):
        raise UsageError(f"spec resources: expected a mapping, got {res!r}")
    check_keys(res, RESOURCE_KEYS, "resources")
    max_concurrent = res.get("max_concurrent")
    if max_concurrent is not None:
        max_concurrent = int_value(max_concurrent, "resources.max_concurrent", 1)

    spec = SweepSpec(name, preset, fixed, search, num_samples, search_seed)
    try:
        spec.base.validate()
    except UsageError as exc:
        raise UsageError(f"spec base: {exc}") from None
    _check_combinations(spec)
    from agents.vecenv import check_env_id

    for env_id in sorted(set(spec.values_of("env_id"))):
        check_env_id(env_id)
    # A trial's threads left to the machine (0) take the CPUs Ray gives it (OMP_NUM_THREADS).
    threads = max(spec.values_of("torch_threads")) or 1
    spec.cpus_per_trial = int_value(
        res.get("cpus_per_trial", threads), "resources.cpus_per_trial", 1
    )
    if threads > spec.cpus_per_trial:
        raise UsageError(
            f"spec: torch_threads {threads} > resources.cpus_per_trial {spec.cpus_per_trial}; "
            "the trials would over-subscribe the cores"
        )
    spec.max_concurrent = max_concurrent
    spec.scheduler = _parse_scheduler(raw.get("scheduler"), spec.max_total_steps)
    spec.validation = _parse_validation(raw.get("validation"))
    return spec


def _parse_validation(raw: Any) -> ValidationSpec | None:
    if raw is None:
        return None
    if not isinstance(raw, dict):
        raise UsageError(f"spec validation: expected a mapping, got {raw!r}")
    check_keys(raw, VALIDATION_KEYS, "validation")
    episodes = int_value(raw.get("episodes", 100), "validation.episodes", 1)
    rank_by = raw.get("rank_by", "worst")
    if rank_by not in RANK_BY:
        raise UsageError(
            f"spec validation.rank_by: {rank_by!r}{suggest(str(rank_by), RANK_BY)}; "
            f"choose one of {', '.join(RANK_BY)}"
        )
    return ValidationSpec(episodes, rank_by)
