"""Every ``Config`` field as a ``train`` command-line flag, made from the dataclass itself.

``--gamma 0.99``, ``--actor-hidden 64 64``, ``--anneal-lr`` / ``--no-anneal-lr``,
``--max-grad-norm none``: one flag per field, its help the field's docstring. A flag that is not
given keeps the preset's value, so presets are the defaults.
"""

from __future__ import annotations

import argparse
import ast
import functools
import inspect
import json
import textwrap
import types
import typing
from dataclasses import fields
from typing import Any

from agents.config import ALGOS, ICM_VARIANTS, POSITIVE_INT_FIELDS, Config

# Shorter names the command line has always had for two fields.
ALIASES = {"env_id": ("--env",), "total_steps": ("--steps",)}
CHOICES = {"algo": ALGOS, "icm_variant": ICM_VARIANTS}


@functools.cache
def field_docs() -> dict[str, str]:
    """Each Config field's docstring (the string literal under it), whitespace collapsed."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(Config)))
    body = tree.body[0].body
    docs = {}
    for node, after in zip(body, body[1:], strict=False):
        documented = isinstance(after, ast.Expr) and isinstance(after.value, ast.Constant)
        if isinstance(node, ast.AnnAssign) and documented and isinstance(after.value.value, str):
            docs[node.target.id] = " ".join(after.value.value.replace("``", "").split())
    return docs


def flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def _int(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None


def positive_int(text: str) -> int:
    """argparse type: an integer > 0."""
    value = _int(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {value}")
    return value


def json_object(text: str) -> dict:
    """argparse type: a JSON object, such as '{"friction_scale_range": [0.7, 1.3]}'."""
    try:
        value = json.loads(text)
    except json.JSONDecodeError as err:
        raise argparse.ArgumentTypeError(f"not JSON ({err}): {text!r}") from None
    if not isinstance(value, dict):
        raise argparse.ArgumentTypeError(f"not a JSON object: {text!r}")
    return value


def _optional(parse):
    def parse_or_none(text: str):
        return None if text.lower() == "none" else parse(text)

    return parse_or_none


def add_config_flags(parser: argparse.ArgumentParser) -> None:
    """One flag per Config field; an unset flag leaves no attribute on the parsed args."""
    hints = typing.get_type_hints(Config)
    docs = field_docs()
    group = parser.add_argument_group("run settings (default: the preset's)")
    for f in fields(Config):
        hint = hints[f.name]
        kwargs: dict[str, Any] = {"dest": f.name, "default": argparse.SUPPRESS}
        args = typing.get_args(hint)
        if hint is bool:
            kwargs["action"] = argparse.BooleanOptionalAction
        elif typing.get_origin(hint) is dict:
            kwargs.update(type=json_object, metavar="JSON")
        elif typing.get_origin(hint) is tuple:
            kwargs.update(nargs="+", type=args[0], metavar="N")
        elif typing.get_origin(hint) in (typing.Union, types.UnionType) and type(None) in args:
            (inner,) = (a for a in args if a is not type(None))
            kwargs.update(type=_optional(inner), metavar=f"{inner.__name__.upper()}|none")
        elif hint is int:
            kwargs["type"] = positive_int if f.name in POSITIVE_INT_FIELDS else _int
        else:
            kwargs["type"] = hint
            if f.name in CHOICES:
                kwargs["choices"] = CHOICES[f.name]
        help_text = docs.get(f.name, "").replace("%", "%%")
        group.add_argument(flag(f.name), *ALIASES.get(f.name, ()), help=help_text, **kwargs)


def config_changes(args: argparse.Namespace) -> dict[str, Any]:
    """The Config fields given on the command line, with their parsed values."""
    names = {f.name for f in fields(Config)}
    changes = {k: v for k, v in vars(args).items() if k in names}
    return {k: tuple(v) if isinstance(v, list) else v for k, v in changes.items()}
