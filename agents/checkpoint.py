"""Checkpoints: atomic writes, validated loads with clear CheckpointError messages.

A checkpoint is a dict of tensors and plain Python values only, so it loads with
``torch.load(weights_only=True)`` (no arbitrary pickle code runs on load).
"""

from __future__ import annotations

import math
import os
import warnings
from pathlib import Path
from typing import Any

import torch

from agents.config import Config
from agents.errors import AgentsError, CheckpointError
from agents.history import network_input_dim
from agents.icm import make_icm
from agents.networks import Actor, Critic

FORMAT_VERSION = 1
CHECKPOINT_NAME = "checkpoint.pt"  # where a run resumes from: its latest state
BEST_NAME = "best.pt"  # its best walker on validation episodes, where it validates (validation)
REQUIRED_KEYS = (
    "format_version",
    "env_id",
    "algo",
    "config",
    "architecture",
    "actor",
    "critic",
    "normalizer",
    "counters",
)
# What a TQC walker keeps beside its Actor (agents.tqc_actor.tqc_parts), so that another run
# starts from its policy as it stood: its log-sigma head and its log entropy coefficient.
TQC_LOG_STD = "tqc_log_std"
TQC_LOG_ALPHA = "tqc_log_ent_coef"


# Trained policies that ship with the package, loaded by name (``evaluate ppo-seed``).
PRETRAINED_DIR = Path(__file__).resolve().parent / "pretrained"


def pretrained_names() -> list[str]:
    return sorted(p.stem for p in PRETRAINED_DIR.glob("*.pt"))


def resolve(path: str | os.PathLike) -> Path:
    """A checkpoint file, a run directory, or a shipped policy's name. A run directory gives
    its walker: ``best.pt`` where the run chose one on validation episodes, else the latest
    ``checkpoint.pt``."""
    p = Path(path)
    if p.is_dir():
        if (p / BEST_NAME).exists():
            return p / BEST_NAME
        p = p / CHECKPOINT_NAME
        if not p.exists():
            raise CheckpointError(f"no {CHECKPOINT_NAME} in run directory {p.parent}")
    elif not p.exists():
        shipped = PRETRAINED_DIR / f"{path}.pt"
        if shipped.exists():
            return shipped
        names = ", ".join(pretrained_names()) or "none"
        raise CheckpointError(f"checkpoint not found: {p} (shipped policies: {names})")
    return p


def export_policy(src: str | os.PathLike, dst: str | os.PathLike) -> Path:
    """Write a run's policy alone (no optimizer or env state): small enough to ship."""
    payload = load_checkpoint(src)
    slim = {key: payload[key] for key in REQUIRED_KEYS}
    slim["recent_returns"] = payload.get("recent_returns", [])
    slim.update({key: payload[key] for key in (TQC_LOG_STD, TQC_LOG_ALPHA) if key in payload})
    return save_checkpoint(dst, slim)


def save_checkpoint(path: str | os.PathLike, payload: dict[str, Any]) -> Path:
    """Write ``payload`` atomically: a temp file in the same directory, fsync, os.replace.

    A crash (even SIGKILL) mid-write leaves the previous checkpoint intact.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        with open(tmp, "wb") as f:
            torch.save(payload, f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def load_checkpoint(
    path: str | os.PathLike,
    env_id: str | None = None,
    architecture: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Load and check a checkpoint.

    Raises CheckpointError if it is missing, not a readable checkpoint (whatever its bytes),
    of another format version, holds fields of the wrong kind (see ``check_payload``), or
    (when given) is for another env id or another network architecture.
    """
    p = resolve(path)
    payload = _read(p)
    check_payload(payload, p)
    if env_id is not None and payload["env_id"] != env_id:
        raise CheckpointError(f"{p} was trained on {payload['env_id']!r}, not {env_id!r}")
    if architecture is not None and payload["architecture"] != architecture:
        diff = describe_mismatch(payload["architecture"], architecture)
        raise CheckpointError(f"{p} holds another architecture: {diff}")
    return payload


def _read(p: Path) -> Any:
    """``torch.load`` of ``p``, any failure a CheckpointError.

    On arbitrary bytes the weights-only unpickler and the zip reader raise nearly any exception
    type (IndexError and KeyError from a garbled pickle stack or memo, struct.error, TypeError,
    UnicodeDecodeError, ...), so everything short of an interrupt means "not readable"; torch's
    warnings about the odd pickle protocols of garbage are dropped with it.
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            payload = torch.load(p, map_location="cpu", weights_only=True)
        except Exception as exc:  # the file's bytes decide the type: see above
            raise CheckpointError(
                f"{p} is not a readable checkpoint (corrupt or truncated file?) "
                f"[{type(exc).__name__}]"
            ) from None
    for w in caught:  # a readable file's warnings are the caller's to see
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return payload


def check_payload(payload: Any, p: Path | str = "checkpoint") -> None:
    """CheckpointError unless ``payload`` has this format's fields, each of the kind the code
    that reads it expects, so a well-formed pickle of other content is refused here with a
    message instead of failing later in evaluation, recording, export or resume."""
    if not isinstance(payload, dict) or any(k not in payload for k in REQUIRED_KEYS):
        raise CheckpointError(f"{p} is not an agents checkpoint (missing fields)")
    version = payload["format_version"]
    if not _is_int(version) or version != FORMAT_VERSION:
        raise CheckpointError(
            f"{p} has checkpoint format {version!r}, this code reads format {FORMAT_VERSION}"
        )
    problem = _field_problem(payload)
    if problem is not None:
        raise CheckpointError(f"{p} is not an agents checkpoint ({problem})")


def _is_int(x: Any) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


def _is_number(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)


def _is_str_dict(x: Any) -> bool:
    return isinstance(x, dict) and all(isinstance(k, str) for k in x)


def _tensors_problem(name: str, state: Any) -> str | None:
    """A module's state dict: names to dense tensors, finite where floating-point."""
    if not _is_str_dict(state) or not state:
        return f"{name} is not a dict of named tensors"
    for key, value in state.items():
        if not isinstance(value, torch.Tensor) or value.layout != torch.strided:
            return f"{name}[{key!r}] is not a dense tensor"
        if value.is_floating_point() and not torch.isfinite(value).all():
            return f"{name}[{key!r}] holds non-finite values"
    return None


def _field_problem(payload: dict[str, Any]) -> str | None:
    """What is wrong with the fields, or None."""
    for key in ("env_id", "algo"):
        if not isinstance(payload[key], str):
            return f"{key} is {type(payload[key]).__name__}, not a string"
    cfg, problem = _config(payload["config"])
    if cfg is None:
        return f"config: {problem}"
    arch = payload["architecture"]
    if not _is_str_dict(arch):
        return "architecture is not a dict"
    for key in ("obs_dim", "act_dim"):
        if not _is_int(arch.get(key)) or arch[key] <= 0:
            return f"architecture {key} is {arch.get(key)!r}, not a positive integer"
    if arch.get("obs_history", 1) != cfg.obs_history:  # the key is absent at 1
        return (
            f"architecture obs_history is {arch.get('obs_history', 1)!r}, its config's "
            f"{cfg.obs_history}"
        )
    problem = _networks_problem(payload, cfg)
    if problem is not None:
        return problem
    problem = _normalizer_problem(payload["normalizer"], [arch["obs_dim"]])
    if problem is not None:
        return f"normalizer: {problem}"
    counters = payload["counters"]
    if not _is_str_dict(counters):
        return "counters is not a dict"
    for key in ("global_step", "updates"):
        if not _is_int(counters.get(key)) or counters[key] < 0:
            return f"counters {key} is {counters.get(key)!r}, not a count"
    return _optional_problem(payload, cfg)


def _config(config: Any) -> tuple[Config | None, str | None]:
    """The checkpoint's Config, or None and what is wrong with it."""
    if not _is_str_dict(config):
        return None, "not a dict"
    try:
        cfg = Config.from_dict(config).validate()
    except (AgentsError, TypeError, ValueError, AttributeError) as exc:
        return None, str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    # The fields that validate() leaves to the type annotations.
    if not isinstance(cfg.env_id, str) or not (
        cfg.init_from is None or isinstance(cfg.init_from, str)
    ):
        return None, "env_id or init_from is not a string"
    if not _is_int(cfg.seed):
        return None, f"seed is {cfg.seed!r}, not an integer"
    for name in ("normalize_advantages", "anneal_lr", "normalize_obs", "normalize_rewards"):
        if not isinstance(getattr(cfg, name), bool):
            return None, f"{name} is {getattr(cfg, name)!r}, not a bool"
    return cfg, None


_FLOATS = (torch.float32, torch.float64)
_COUNTS = (torch.int32, torch.int64)


def _finite_floats(value: Any, shape: tuple[int, ...]) -> bool:
    """Whether ``value`` is a plain tensor of finite float32 or float64 values of ``shape``:
    what a run's saved observations and returns must be to go on from."""
    return _plain_tensor(value, shape, _FLOATS)


def _plain_tensor(value: Any, shape: tuple[int, ...], dtypes: tuple[torch.dtype, ...]) -> bool:
    """Whether ``value`` is a tensor of finite values of one of ``dtypes`` and of ``shape``
    that numpy takes as it is (numpy cannot take bfloat16, a sparse or grad-tracking tensor)."""
    return (
        isinstance(value, torch.Tensor)
        and value.layout == torch.strided
        and value.dtype in dtypes
        and not value.requires_grad
        and tuple(value.shape) == shape
        and bool(torch.isfinite(value).all())
    )


def _episode_lengths(value: Any, n: int, dtypes: tuple[torch.dtype, ...] = _COUNTS) -> bool:
    """Whether ``value`` is the ``n`` envs' step counts of the episodes under way."""
    return _plain_tensor(value, (n,), dtypes) and bool((value >= 0).all())


def _shapes_problem(
    name: str, state: dict[str, torch.Tensor], module: torch.nn.Module
) -> str | None:
    """Whether ``state`` has the names and shapes of ``module``'s (on the meta device: its
    widths come from the file, so nothing of that size is allocated to find out)."""
    want = {k: tuple(v.shape) for k, v in module.state_dict().items()}
    have = {k: tuple(v.shape) for k, v in state.items()}
    if want == have:
        return None
    for key in sorted(set(want) | set(have)):
        if want.get(key) != have.get(key):
            return (
                f"{name}[{key!r}] has shape {have.get(key)}, its config's network {want.get(key)}"
            )
    return None  # pragma: no cover (the dicts differ, so some key does)


def _networks_problem(payload: dict[str, Any], cfg: Config) -> str | None:
    """The networks' tensors against those the checkpoint's own config and sizes build."""
    arch = payload["architecture"]
    obs_dim, act_dim = network_input_dim(arch["obs_dim"], cfg.obs_history), arch["act_dim"]
    with torch.device("meta"):
        modules: dict[str, torch.nn.Module] = {
            "actor": Actor(obs_dim, act_dim, cfg.actor_hidden, cfg.log_std_init),
            "critic": Critic(obs_dim, cfg.critic_hidden),
        }
        if cfg.algo == "tqc":  # its critics are sb3-contrib's quantile nets (agents.tqc)
            del modules["critic"]
            problem = _tensors_problem("critic", payload["critic"])
            if problem is not None:
                return problem
        if cfg.algo == "ppo-icm" and payload.get("icm") is not None:
            modules["icm"] = make_icm(cfg, obs_dim, act_dim)
    for name, module in modules.items():
        problem = _tensors_problem(name, payload[name]) or _shapes_problem(
            name, payload[name], module
        )
        if problem is not None:
            return problem
    return None


def _tqc_parts_problem(payload: dict[str, Any], cfg: Config) -> str | None:
    """A TQC walker's log-sigma head and log entropy coefficient, where it has them (one
    saved before they were kept has neither)."""
    if TQC_LOG_STD not in payload and TQC_LOG_ALPHA not in payload:
        return None
    act_dim = payload["architecture"]["act_dim"]
    head = payload.get(TQC_LOG_STD)
    want = {"weight": (act_dim, cfg.actor_hidden[-1]), "bias": (act_dim,)}
    if not (
        cfg.algo == "tqc"
        and _is_str_dict(head)
        and head.keys() == want.keys()
        and all(_finite_floats(head[k], shape) for k, shape in want.items())
        and _finite_floats(payload.get(TQC_LOG_ALPHA), (1,))
    ):
        return (
            f"{TQC_LOG_STD} and {TQC_LOG_ALPHA} are not a tqc walker's log-sigma head "
            f"({act_dim} x {cfg.actor_hidden[-1]} and {act_dim}) and log entropy coefficient (1)"
        )
    return None


def _normalizer_problem(state: Any, dims: list[int]) -> str | None:
    """What is wrong with a RunningNormalizer's state of shape ``dims``, or None."""
    if not _is_str_dict(state) or any(
        k not in state for k in ("shape", "count", "mean", "m2", "clip", "eps")
    ):
        return "not a dict of shape, count, mean, m2, clip and eps"
    shape = state["shape"]
    if not isinstance(shape, list | tuple) or list(shape) != dims:
        return f"shape {shape!r} is not {dims}"
    if not _is_int(state["count"]) or state["count"] < 0:
        return f"count {state['count']!r} is not a count"
    for key in ("mean", "m2"):
        t = state[key]
        if not isinstance(t, torch.Tensor) or not t.is_floating_point() or list(t.shape) != dims:
            return f"{key} is not a floating-point tensor of shape {tuple(dims)}"
        if not torch.isfinite(t).all():
            return f"{key} holds non-finite values"
    if (state["m2"] < 0).any():
        return "m2 holds negative sums of squares"
    if not _is_number(state["clip"]) or state["clip"] <= 0:
        return f"clip {state['clip']!r} is not a positive number"
    if not _is_number(state["eps"]) or state["eps"] < 0:
        return f"eps {state['eps']!r} is not a number >= 0"
    return None


def _optional_problem(payload: dict[str, Any], cfg: Config) -> str | None:
    """The fields a training run's checkpoint adds (a shipped policy may lack them)."""
    if "validation" in payload:
        validation, steps = payload["validation"], ("next_step", "best_step", "last_step")
        best = validation.get("best") if _is_str_dict(validation) else None
        if not (
            _is_str_dict(validation)
            and all(_is_int(validation.get(k)) for k in steps)
            and isinstance(best, float | int)
            and not isinstance(best, bool)
            and (math.isfinite(best) or best == -math.inf)  # -inf before the first validation
        ):
            return "validation is not a dict of next_step, best, best_step and last_step"
    returns = payload.get("recent_returns", [])
    if not isinstance(returns, list) or not all(_is_number(r) for r in returns):
        return "recent_returns is not a list of numbers"
    problem = _tqc_parts_problem(payload, cfg)
    if problem is not None:
        return problem
    icm = payload.get("icm")
    if icm is not None and cfg.algo != "ppo-icm":
        problem = _tensors_problem("icm", icm)  # not checked against a module above
        if problem is not None:
            return problem
    for key in ("actor_opt", "critic_opt", "icm_opt"):
        if key not in payload or (key == "icm_opt" and payload[key] is None):
            continue  # a shipped policy has no optimizers; a PPO run no curiosity module
        opt = payload[key]
        if not (
            _is_str_dict(opt)
            and isinstance(opt.get("state"), dict)  # keyed by parameter index
            and isinstance(opt.get("param_groups"), list)
            and all(
                _is_str_dict(g) and isinstance(g.get("params"), list) for g in opt["param_groups"]
            )
        ):
            return f"{key} is not an optimizer's state dict"
    if "collector" in payload:
        col = payload["collector"]
        if not _is_str_dict(col) or not _is_int(col.get("episodes")):
            return "collector is not a dict with an episode count"
        n, obs_dim = cfg.num_envs, payload["architecture"]["obs_dim"]
        if not _finite_floats(col.get("obs_raw"), (n, obs_dim)):
            return f"collector obs_raw is not a finite float tensor of shape {(n, obs_dim)}"
        if not _finite_floats(col.get("ep_return"), (n,)):
            return f"collector ep_return is not the {n} envs' finite returns"
        # Older runs saved float lengths; they resume as they are.
        if not _episode_lengths(col.get("ep_length"), n, _COUNTS + _FLOATS):
            return f"collector ep_length is not the {n} envs' episode lengths"
        if "history" in col or cfg.obs_history > 1:  # none before memory: K = 1, obs_raw's
            want = (n, cfg.obs_history, obs_dim)
            if not _finite_floats(col.get("history"), want):
                return f"collector history is not a finite float tensor of shape {want}"
    if "view" in payload:  # a TQC run's (agents.tqc.LearnerView)
        view, n = payload["view"], cfg.num_envs
        frames = (n, cfg.obs_history, payload["architecture"]["obs_dim"])
        if not (
            _is_str_dict(view)
            and _finite_floats(view.get("frames"), frames)
            and _finite_floats(view.get("returns"), (n,))
            and _episode_lengths(view.get("lengths"), n)
            and all(_is_int(view.get(c)) and view[c] >= 0 for c in ("global_step", "episodes"))
        ):
            return f"view is not the state of {n} envs' stacks of shape {frames[1:]}"
    if "reward_scaler" in payload:
        scaler, num_envs = payload["reward_scaler"], cfg.num_envs
        returns = scaler.get("returns") if _is_str_dict(scaler) else None
        if not _finite_floats(returns, (num_envs,)):
            return f"reward_scaler is not a dict with the {num_envs} envs' finite returns"
        problem = _normalizer_problem(scaler.get("stats"), [1])
        if problem:
            return f"reward_scaler stats: {problem}"
    if "rng" in payload and not _is_str_dict(payload["rng"]):
        return "rng is not a dict"
    if "env_state" in payload:  # a native vector env's snapshot, or one per env (vecenv)
        state = payload["env_state"]
        if not (isinstance(state, list) or (_is_str_dict(state) and "native" in state)):
            return "env_state is not an env snapshot"
    return None


def describe_mismatch(found: dict[str, Any], expected: dict[str, Any]) -> str:
    """'key: checkpoint X, expected Y' for each differing key."""
    keys = sorted(set(found) | set(expected))
    return "; ".join(
        f"{k}: checkpoint {found.get(k)!r}, expected {expected.get(k)!r}"
        for k in keys
        if found.get(k) != expected.get(k)
    )


def load_module_state(module: torch.nn.Module, state: dict[str, Any], what: str) -> None:
    """``load_state_dict`` with the shape/key error turned into a CheckpointError."""
    try:
        module.load_state_dict(state)
    except RuntimeError as exc:
        raise CheckpointError(
            f"checkpoint {what} does not fit this architecture: {str(exc).splitlines()[0]}"
        ) from None
