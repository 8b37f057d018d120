"""Strict loading: :class:`ConfigError` and the field checks every loader uses.

The base of the configuration modules: it imports nothing of the pipeline, so that
:mod:`pipeline.config`, :mod:`pipeline.materials` and :mod:`pipeline.registry` can all use it
without importing one another in a circle. :mod:`pipeline.config` re-exports every name.
"""

from __future__ import annotations

import math
from typing import Any, Mapping


class ConfigError(ValueError):
    """Invalid configuration. ``str(err)`` is a one-line message for the user."""


def _where(ctx: str, key: str) -> str:
    return f"{ctx}.{key}" if ctx else key


def check_keys(data: Mapping[str, Any], allowed: tuple[str, ...] | list[str], ctx: str) -> None:
    """Reject keys not in ``allowed``, naming the first unknown one and the allowed set."""
    if not isinstance(data, Mapping):
        raise ConfigError(f"{ctx or 'configuration'}: expected a mapping, got {type(data).__name__} {data!r}")
    for key in data:
        if key not in allowed:
            raise ConfigError(
                f"{_where(ctx, str(key))}: unknown key; allowed keys are {', '.join(sorted(allowed))}"
            )


def as_float(value: Any, ctx: str, *, minimum: float | None = None, exclusive: bool = False,
             maximum: float | None = None) -> float:
    """A finite float (ints accepted, bools and strings rejected) within the given bounds."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{ctx}: expected a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ConfigError(f"{ctx}: expected a finite number, got {value!r}")
    if minimum is not None and (v < minimum or (exclusive and v == minimum)):
        op = ">" if exclusive else ">="
        raise ConfigError(f"{ctx}: got {value!r}; allowed: a number {op} {minimum:g}")
    if maximum is not None and v > maximum:
        raise ConfigError(f"{ctx}: got {value!r}; allowed: a number <= {maximum:g}")
    return v


def as_int(value: Any, ctx: str, *, minimum: int | None = None) -> int:
    """An integer (floats with integral value rejected, to catch 1.5 vs 1 typos)."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConfigError(f"{ctx}: expected an integer, got {value!r}")
    if minimum is not None and value < minimum:
        raise ConfigError(f"{ctx}: got {value!r}; allowed: an integer >= {minimum}")
    return int(value)


def as_choice(value: Any, ctx: str, choices: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in choices:
        raise ConfigError(f"{ctx}: got {value!r}; allowed: {', '.join(choices)}")
    return value


def as_str(value: Any, ctx: str) -> str:
    if not isinstance(value, str) or not value:
        raise ConfigError(f"{ctx}: expected a non-empty string, got {value!r}")
    return value
