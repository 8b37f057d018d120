"""The one catalogue of built-in cases, and resolution of run options into a RunConfig.

The built-in cases are data in three modules, each in the form a study file uses for a
user-defined case (``cases:`` mapping in YAML), so built-in and user cases go through one
loader (:func:`pipeline.registry.case_from_dict`, by the dimension a case declares):

- :mod:`pipeline.oned.paper_cases`: the paper's test1, test2, test2-price and test3;
- :mod:`pipeline.oned.standard_cases`: the standard 1D problems beyond the paper;
- :mod:`pipeline.oned.strength_cases`: the 1D cases with elastic-plastic strength;
- :mod:`pipeline.twod.cases`: the 2D cases (the paper's cases extruded, Noh, the impact).

:func:`builtin` merges them (a name is unique across all of them: a test checks it);
:func:`names` and :func:`get` answer from it, :func:`make_run` turns a case and run options
into a :class:`~pipeline.config.RunConfig`. Nothing here is a code path per case.
"""

from __future__ import annotations

from typing import Any, Mapping

from .config import Case, ConfigError, Numerics, RunConfig
from .oned.paper_cases import BUILTIN  # noqa: F401  (the paper's 1D cases, as before)
from .registry import case_from_dict
from .oned.standard_cases import BUILTIN as STANDARD
from .oned.strength_cases import BUILTIN as STRENGTH
from .twod.cases import BUILTIN as BUILTIN_2D


def builtin() -> dict[str, Mapping[str, Any]]:
    """Every built-in case by name: the paper's, the standard problems, the strength cases and
    the 2D ones."""
    return {**BUILTIN, **STANDARD, **STRENGTH, **BUILTIN_2D}


def names() -> tuple[str, ...]:
    return tuple(builtin())


def get(name: str, extra: Mapping[str, Mapping[str, Any]] | None = None) -> Case:
    """The case ``name``: a built-in one (1D or 2D), or one defined in ``extra`` (a study's
    ``cases:``); a mapping with ``dimension: 2`` gives a 2D case."""
    if extra and name in extra:
        return case_from_dict(name, extra[name])
    known = builtin()
    if name not in known:
        allowed = sorted(set(known) | set(extra or {}))
        raise ConfigError(f"case: got {name!r}; allowed: {', '.join(allowed)}")
    return case_from_dict(name, known[name])


def make_run(case: str | Case, extra: Mapping[str, Mapping[str, Any]] | None = None, **options: Any) -> RunConfig:
    """A resolved :class:`RunConfig` from a case (name or object) and run options.

    Options are :class:`pipeline.config.Numerics` fields; ``None`` values are dropped (so CLI
    flags left unset take the defaults). ``mach_ratio`` is applied to the case's materials.
    """
    base = get(case, extra) if isinstance(case, str) else case
    opts = {k: v for k, v in options.items() if v is not None}
    if base.mach_material is not None and opts.get("mach_ratio") is None:
        # canonical form: the effective ratio is always explicit, so that leaving it unset and
        # giving the case's own value are the same run (same run_id)
        opts["mach_ratio"] = base.material(base.mach_material).param("Ma")
    numerics = Numerics.from_dict(opts)
    return RunConfig(case=base.with_mach_ratio(numerics.mach_ratio), numerics=numerics)
