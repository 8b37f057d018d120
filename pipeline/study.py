"""Study files: strict loading, pure expansion into runs, and the Dask cluster the runs go to.

A study (``studies/*.yaml``, format in ``docs/sweep.md``) names one or more *groups*; each group
takes one or more cases, fixed run options, axes to sweep (their Cartesian product), optional
zipped axes (values that vary together) and exclusions. Any :class:`pipeline.config.Numerics`
field except ``t_end`` can be fixed, swept, zipped or excluded; ``t_end`` is per group (a
number or ``auto``). A study may define new layered cases under ``cases:`` in the form of
:data:`pipeline.cases.BUILTIN` entries.

Expansion (:meth:`Study.runs`) is a pure function of the study: the same study, however it is
written (key order, ``1`` or ``1.0``, a fixed option or a one-value axis, one group or several),
gives the same runs with the same ``run_id`` (:attr:`pipeline.config.RunConfig.run_id`, a hash
of the canonical configuration).

Loading is strict (``yaml.safe_load`` only; nothing in a study is evaluated as code): an unknown
key, a value of the wrong type, an empty axis, an unknown case or scheme, a value out of range
raise :class:`~pipeline.config.ConfigError` naming the file, the key, what was given and what is
allowed. :func:`load_study` expands the study once, so every run configuration is validated
before anything runs or is written.

The Dask cluster the runs go to is :mod:`pipeline.cluster`'s.
"""

from __future__ import annotations

import itertools
import math
import os
import re
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any, Iterable, Mapping

import yaml

from . import cases as _cases
from .config import (GRADIENT_AVERAGES, INTEGRATORS, LAYOUTS, SCHEMES, T_END_CAP, Case, ConfigError, Numerics,
                     RunConfig)
from .registry import case_from_dict

#: run options a study may fix, sweep, zip or exclude on (t_end is a group key of its own)
OPTION_KEYS: tuple[str, ...] = tuple(f for f in Numerics.field_names() if f != "t_end")
#: keys of a group
GROUP_KEYS = ("name", "case", "fixed", "axes", "zip", "exclude", "t_end", "t_end_cap")
#: keys of the top level of a study file (group keys are allowed there for a one-group study;
#: with ``groups:``, the top-level ``fixed``, ``t_end`` and ``t_end_cap`` are defaults)
STUDY_KEYS = ("name", "description", "cases", "groups") + GROUP_KEYS[1:]
#: top-level keys that may act as defaults for every group
DEFAULT_KEYS = ("fixed", "t_end", "t_end_cap")
#: expansion larger than this is refused (a typo in an axis should not queue a million runs)
MAX_RUNS = 100_000
#: the order of choice values in ``Study.axes`` (their allowed order, not alphabetical)
_CHOICE_ORDER = {"scheme": SCHEMES, "layout": LAYOUTS, "integrator": INTEGRATORS,
                 "gradient_average": GRADIENT_AVERAGES}
_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.+-]*$")


# --------------------------------------------------------------------------------------------
# Runs and their coordinates
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class RunSpec:
    """One run of a study: its configuration, ``run_id`` and coordinates on ``Study.axes``."""

    config: RunConfig
    run_id: str
    coords: dict[str, Any]
    #: index of the group (in the study file) that produced the run first
    group: int = 0

    def __repr__(self) -> str:
        return f"RunSpec({self.run_id}, {self.coords})"


def coords_of(config: RunConfig, axes: Iterable[str]) -> dict[str, Any]:
    """The coordinates of a run on ``axes``: its Numerics values (defaults included).

    ``'case'`` maps to the case name; ``'mach_ratio'`` to NaN for a case without a Mach
    material. Aggregation rebuilds coordinates from a run file's ``config`` attribute with this.
    """
    out: dict[str, Any] = {}
    for axis in axes:
        if axis == "case":
            out[axis] = config.case.name
        elif axis == "mach_ratio":
            mr = config.numerics.mach_ratio
            out[axis] = math.nan if (config.case.mach_material is None or mr is None) else float(mr)
        elif axis in OPTION_KEYS:
            out[axis] = getattr(config.numerics, axis)
        else:
            raise ConfigError(f"axis {axis!r}: unknown; allowed: case, {', '.join(OPTION_KEYS)}")
    return out


def _sort_values(axis: str, values: Iterable[Any]) -> list[Any]:
    """Distinct values in canonical order: choices in their allowed order, numbers ascending
    (NaN last), case names alphabetically."""
    vals = list(values)
    nan = any(isinstance(v, float) and math.isnan(v) for v in vals)
    distinct: list[Any] = []
    for v in vals:
        if isinstance(v, float) and math.isnan(v):
            continue
        if v not in distinct:
            distinct.append(v)
    if axis in _CHOICE_ORDER:
        order = _CHOICE_ORDER[axis]
        distinct.sort(key=lambda v: order.index(v) if v in order else len(order))
    else:
        distinct.sort()
    return distinct + ([math.nan] if nan else [])


def same_value(a: Any, b: Any) -> bool:
    """Whether two values of an axis are the same: strings equal; numbers to 1e-12 relative,
    NaN the same as NaN (the ``mach_ratio`` of a case without one)."""
    if isinstance(a, str) or isinstance(b, str):
        return a == b
    fa, fb = float(a), float(b)
    if math.isnan(fa) or math.isnan(fb):
        return math.isnan(fa) and math.isnan(fb)
    return math.isclose(fa, fb, rel_tol=1e-12, abs_tol=1e-15)


def problem_label(case: str, mach_ratio: Any = math.nan) -> str:
    """The ``problem`` label of a case at a Mach ratio: ``'test1 Ma=0.5'``, or the case name
    for a case without one (``'test2'``)."""
    mr = float(mach_ratio) if mach_ratio is not None else math.nan
    return case if math.isnan(mr) else f"{case} Ma={mr:g}"


def problem_slug(label: str) -> str:
    """A file-name form of a problem label (``'test1 Ma=0.5'`` -> ``'test1_Ma0.5'``)."""
    return label.replace(" Ma=", "_Ma").replace(" ", "_")


def heatmap_stem(metric: str, key: str, y_axis: str | None) -> str:
    """File stem of a study heat map (``DIR/figures/``): ``L1_P_test2``, ``L1_P_test1_Ma0.5_alpha_e``
    (a problem over ``(alpha_p, alpha_e)``), ``L1_P_test1_mach_ratio`` (a case over its Mach ratios)."""
    return f"{metric}_{problem_slug(key)}" + (f"_{y_axis}" if y_axis else "")


# --------------------------------------------------------------------------------------------
# Validation helpers: every message is "<file>: <key>: <what was given>; allowed: <...>"
# --------------------------------------------------------------------------------------------


class _Ctx:
    """Formats errors with the study file's name and the key's path inside it."""

    def __init__(self, path: str):
        self.path = path

    def error(self, where: str, message: str) -> ConfigError:
        return ConfigError(f"{self.path}: {where}: {message}" if where else f"{self.path}: {message}")

    def keys(self, data: Any, allowed: Iterable[str], where: str, what: str = "a mapping") -> Mapping[str, Any]:
        allowed = tuple(allowed)
        if not isinstance(data, Mapping):
            raise self.error(where or "top level", f"got {_show(data)}; allowed: {what}")
        for key in data:
            if not isinstance(key, str) or key not in allowed:
                loc = f"{where}.{key}" if where else str(key)
                raise self.error(loc, f"unknown key; allowed keys: {', '.join(allowed)}")
        return data

    def known(self, key: Any, where: str) -> None:
        if key not in OPTION_KEYS:
            hint = " (t_end is a group key: t_end: <number> or auto)" if key == "t_end" else ""
            raise self.error(where, f"unknown run option {key!r}{hint}; allowed: {', '.join(OPTION_KEYS)}")

    def option(self, key: str, value: Any, where: str) -> Any:
        """One run option value, checked by :class:`Numerics` itself; returns its normal form."""
        self.known(key, where)
        if value is None and key != "mach_ratio":
            raise self.error(where, f"got null; allowed: {_allowed(key)}")
        try:
            numerics = Numerics.from_dict({key: value})
        except ConfigError as err:
            msg = str(err)
            if msg.startswith(f"{key}: "):
                msg = msg[len(key) + 2:]
            raise self.error(where, msg + _float_hint(value)) from None
        return getattr(numerics, key)

    def values(self, key: str, data: Any, where: str) -> tuple[Any, ...]:
        """A non-empty list of distinct option values."""
        if not isinstance(data, list):
            raise self.error(where, f"got {_show(data)}; allowed: a non-empty list of {_allowed(key)} "
                                    f"(a single value belongs under fixed:)")
        if not data:
            raise self.error(where, f"empty axis; allowed: a non-empty list of {_allowed(key)}")
        out: list[Any] = []
        for i, v in enumerate(data):
            nv = self.option(key, v, f"{where}[{i}]")
            if nv in out:
                raise self.error(f"{where}[{i}]", f"value {v!r} appears twice; allowed: distinct values")
            out.append(nv)
        return tuple(out)

    def number(self, value: Any, where: str, *, minimum: float = 0.0) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.error(where, f"got {_show(value)}; allowed: a number > {minimum:g}{_float_hint(value)}")
        if value <= minimum:
            raise self.error(where, f"got {value!r}; allowed: a number > {minimum:g}")
        return float(value)


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _float_hint(value: Any) -> str:
    if isinstance(value, str):
        try:
            float(value)
        except ValueError:
            return ""
        return " (YAML reads this as a string: write numbers with a decimal point, e.g. 1.0e-4)"
    return ""


def _allowed(key: str) -> str:
    if key in _CHOICE_ORDER:
        return "one of " + ", ".join(_CHOICE_ORDER[key])
    if key in ("refine", "snapshots", "diag_every"):
        return "integers"
    return "numbers"


def _check_unique_keys(text: str, ctx: _Ctx) -> None:
    """Reject a mapping that repeats a key (``yaml.safe_load`` silently keeps the last one).

    Uses ``yaml.compose`` with the safe loader: it builds the node tree only, constructs
    no Python object and evaluates nothing.
    """
    root = yaml.compose(text, Loader=yaml.SafeLoader)
    stack = [(root, "")]
    while stack:
        node, where = stack.pop()
        if isinstance(node, yaml.MappingNode):
            seen: set[str] = set()
            for knode, vnode in node.value:
                key = str(knode.value)
                loc = f"{where}.{key}" if where else key
                if key in seen:
                    raise ctx.error(loc, f"key given twice (line {knode.start_mark.line + 1}); allowed: each key once")
                seen.add(key)
                stack.append((vnode, loc))
        elif isinstance(node, yaml.SequenceNode):
            stack.extend((v, f"{where}[{i}]") for i, v in enumerate(node.value))


# --------------------------------------------------------------------------------------------
# Groups
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Group:
    """One group of a study, validated and in normal form.

    ``axes`` keep the written order (it fixes the order of the runs, not their ids); ``zips``
    are tuples of axes that vary together; an ``exclude`` rule is a tuple of ``(key, values)``
    and removes the runs matching every key of it.
    """

    label: str
    cases: tuple[str, ...]
    fixed: tuple[tuple[str, Any], ...]
    axes: tuple[tuple[str, tuple[Any, ...]], ...]
    zips: tuple[tuple[tuple[str, tuple[Any, ...]], ...], ...]
    exclude: tuple[tuple[tuple[str, tuple[Any, ...]], ...], ...]
    t_end: float | str
    t_end_cap: float
    where: str

    @property
    def swept(self) -> tuple[str, ...]:
        return tuple(k for k, _ in self.axes) + tuple(k for z in self.zips for k, _ in z)

    def size(self) -> int:
        n = len(self.cases)
        for _, vals in self.axes:
            n *= len(vals)
        for z in self.zips:
            n *= len(z[0][1])
        return n

    def combos(self) -> Iterable[dict[str, Any]]:
        """The option combinations of the group (fixed options included), in written order."""
        factors: list[list[tuple[tuple[str, Any], ...]]] = []
        for key, vals in self.axes:
            factors.append([((key, v),) for v in vals])
        for z in self.zips:
            n = len(z[0][1])
            factors.append([tuple((key, vals[i]) for key, vals in z) for i in range(n)])
        for combo in itertools.product(*factors):
            opts = dict(self.fixed)
            for part in combo:
                opts.update(part)
            yield opts

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {}
        if self.label:
            d["name"] = self.label
        d["case"] = list(self.cases)
        if self.fixed:
            d["fixed"] = dict(self.fixed)
        if self.axes:
            d["axes"] = {k: list(v) for k, v in self.axes}
        if self.zips:
            d["zip"] = [{k: list(v) for k, v in z} for z in self.zips]
        if self.exclude:
            d["exclude"] = [{k: list(v) for k, v in rule} for rule in self.exclude]
        d["t_end"] = self.t_end
        d["t_end_cap"] = self.t_end_cap
        return d


def _parse_cases(data: Mapping[str, Any], known_cases: tuple[str, ...], ctx: _Ctx, at) -> tuple[str, ...]:
    """The group's ``case`` (one name or a list of distinct names of ``known_cases``)."""
    if "case" not in data:
        raise ctx.error(at("case"), f"missing; allowed: a case or a list of cases of {', '.join(known_cases)}")
    raw_cases = data["case"]
    case_list = raw_cases if isinstance(raw_cases, list) else [raw_cases]
    if not case_list:
        raise ctx.error(at("case"), f"empty list; allowed: {', '.join(known_cases)}")
    names: list[str] = []
    for i, c in enumerate(case_list):
        loc = at("case") if not isinstance(raw_cases, list) else f"{at('case')}[{i}]"
        if not isinstance(c, str) or c not in known_cases:
            raise ctx.error(loc, f"got {_show(c)}; allowed: {', '.join(known_cases)}")
        if c in names:
            raise ctx.error(loc, f"case {c!r} appears twice; allowed: distinct cases")
        names.append(c)
    return tuple(names)


def _parse_fixed(base: Any, ctx: _Ctx, loc: str) -> dict[str, Any]:
    """A ``fixed:`` mapping of run option to value, each value in its normal form."""
    if base is None:
        return {}
    if not isinstance(base, Mapping):
        raise ctx.error(loc, f"got {_show(base)}; allowed: a mapping of run option to value")
    return {key: ctx.option(key, value, f"{loc}.{key}") for key, value in base.items()}


class _Claims:
    """The options a group sweeps, each claimed once (and never also fixed)."""

    def __init__(self, ctx: _Ctx, fixed: Mapping[str, Any]) -> None:
        self.ctx, self.fixed, self.taken = ctx, fixed, {}

    def claim(self, key: Any, loc: str) -> None:
        self.ctx.known(key, loc)
        if key in self.taken:
            raise self.ctx.error(loc, f"{key!r} is already swept at {self.taken[key]}; allowed: an option swept once")
        if key in self.fixed:
            raise self.ctx.error(loc, f"{key!r} is also fixed; allowed: an option either fixed or swept")
        self.taken[key] = loc


def _parse_axes(raw_axes: Any, claims: _Claims, ctx: _Ctx, loc0: str) -> tuple[tuple[str, tuple[Any, ...]], ...]:
    """``axes:``: a mapping of run option to a non-empty list of distinct values."""
    raw_axes = raw_axes or {}
    if not isinstance(raw_axes, Mapping):
        raise ctx.error(loc0, f"got {_show(raw_axes)}; allowed: a mapping of run option to a list of values")
    axes = []
    for key, vals in raw_axes.items():
        loc = f"{loc0}.{key}"
        claims.claim(key, loc)
        axes.append((key, ctx.values(key, vals, loc)))
    return tuple(axes)


def _parse_zips(raw_zip: Any, claims: _Claims, ctx: _Ctx, loc0: str):
    """``zip:``: one or a list of mappings of two or more run options to equal-length lists."""
    if raw_zip is None:
        return ()
    zips = []
    zip_list = raw_zip if isinstance(raw_zip, list) else [raw_zip]
    for zi, z in enumerate(zip_list):
        zloc = loc0 if not isinstance(raw_zip, list) else f"{loc0}[{zi}]"
        if not isinstance(z, Mapping) or len(z) < 2:
            raise ctx.error(zloc, f"got {_show(z)}; allowed: a mapping of two or more run options to lists of equal length")
        entries = []
        for key, vals in z.items():
            claims.claim(key, f"{zloc}.{key}")
            entries.append((key, ctx.values(key, vals, f"{zloc}.{key}")))
        n0 = len(entries[0][1])
        for key, vals in entries[1:]:
            if len(vals) != n0:
                raise ctx.error(f"{zloc}.{key}", f"got {len(vals)} values but {entries[0][0]} has {n0}; "
                                "allowed: zipped axes of equal lengths")
        zips.append(tuple(entries))
    return tuple(zips)


def _parse_excludes(raw_ex: Any, names: tuple[str, ...], ctx: _Ctx, loc0: str):
    """``exclude:``: a list of rules, each a mapping of key (``case`` or a run option) to a
    value or a list of values."""
    if raw_ex is None:
        return ()
    if not isinstance(raw_ex, list):
        raise ctx.error(loc0, f"got {_show(raw_ex)}; allowed: a list of rules (mappings of key to value or list of values)")
    exclude = []
    for ei, rule in enumerate(raw_ex):
        rloc = f"{loc0}[{ei}]"
        if not isinstance(rule, Mapping) or not rule:
            raise ctx.error(rloc, f"got {_show(rule)}; allowed: a non-empty mapping of key to value or list of values")
        entries = []
        for key, vals in rule.items():
            loc = f"{rloc}.{key}"
            vlist = vals if isinstance(vals, list) else [vals]
            if not vlist:
                raise ctx.error(loc, "empty list; allowed: a value or a non-empty list of values")
            if key == "case":
                for c in vlist:
                    if not isinstance(c, str) or c not in names:
                        raise ctx.error(loc, f"got {_show(c)}; allowed: the group's cases {', '.join(names)}")
                entries.append((key, tuple(vlist)))
            else:
                ctx.known(key, loc)
                entries.append((key, tuple(ctx.option(key, v, loc) for v in vlist)))
        exclude.append(tuple(entries))
    return tuple(exclude)


def _parse_t_end(data: Mapping[str, Any], defaults: Mapping[str, Any], ctx: _Ctx, at) -> tuple[float | str, float]:
    """``(t_end, t_end_cap)`` of the group: its own, else the study's defaults."""
    t_end = data.get("t_end", defaults.get("t_end", "auto"))
    t_loc = at("t_end") if "t_end" in data else "t_end"
    if t_end != "auto":
        if isinstance(t_end, str):
            raise ctx.error(t_loc, f"got {_show(t_end)}; allowed: auto or a number > 0{_float_hint(t_end)}")
        t_end = ctx.number(t_end, t_loc)
    cap = data.get("t_end_cap", defaults.get("t_end_cap", T_END_CAP))
    cap = ctx.number(cap, at("t_end_cap") if "t_end_cap" in data else "t_end_cap")
    return t_end, cap


def _parse_group(data: Mapping[str, Any], defaults: Mapping[str, Any], known_cases: tuple[str, ...],
                 ctx: _Ctx, where: str) -> Group:
    """One group of a study file, validated (``where``: its place in the file, e.g.
    ``groups[2]``; empty for a one-group study written at the top level)."""
    ctx.keys(data, GROUP_KEYS, where, "a mapping with keys " + ", ".join(GROUP_KEYS))
    at = (lambda key: f"{where}.{key}") if where else (lambda key: key)
    label = data.get("name", "")
    if not isinstance(label, str):
        raise ctx.error(at("name"), f"got {_show(label)}; allowed: a string")
    names = _parse_cases(data, known_cases, ctx, at)
    # the top-level fixed options are defaults: the group's own fixed options and axes win
    default_fixed = _parse_fixed(defaults.get("fixed"), ctx, "fixed")
    fixed = _parse_fixed(data.get("fixed"), ctx, at("fixed"))
    claims = _Claims(ctx, fixed)
    axes = _parse_axes(data.get("axes"), claims, ctx, at("axes"))
    zips = _parse_zips(data.get("zip"), claims, ctx, at("zip"))
    exclude = _parse_excludes(data.get("exclude"), names, ctx, at("exclude"))
    t_end, cap = _parse_t_end(data, defaults, ctx, at)
    merged = {k: v for k, v in default_fixed.items() if k not in claims.taken}
    merged.update(fixed)
    return Group(label=label, cases=names, fixed=tuple(sorted(merged.items())), axes=axes,
                 zips=zips, exclude=exclude, t_end=t_end, t_end_cap=cap, where=where)


def _excluded(rule: tuple[tuple[str, tuple[Any, ...]], ...], config: RunConfig) -> bool:
    for key, vals in rule:
        have = config.case.name if key == "case" else getattr(config.numerics, key)
        if have not in vals:
            return False
    return True


# --------------------------------------------------------------------------------------------
# t_end: auto
# --------------------------------------------------------------------------------------------

def valid_until(case: Case) -> float:
    """Until when the solution that scores ``case`` holds, asked of the case's solver
    (:func:`pipeline.registry.valid_until`: the exact solution's ``valid_until``, ``inf`` for a
    case scored by a reference run); a failure of the exact solver on a user case becomes a
    one-line :class:`ConfigError`."""
    from .registry import valid_until as solver_valid_until

    try:
        return float(solver_valid_until(case))
    except ConfigError:
        raise
    except Exception as err:  # the exact solver failed on this case: a user-fixable problem
        raise ConfigError(f"the exact solution of case {case.name!r} failed ({type(err).__name__}: "
                          f"{' '.join(str(err).split())[:200]}); allowed: give t_end as a number") from None


def paper_ran(base: Case, mach_ratio: float | None) -> bool:
    """Whether the case's own end time applies at this mach_ratio: the case's own Ma, or a
    ratio listed in ``t_end_by_mach`` (test1: 2, and 0.5 of the paper's Fig. 3)."""
    if base.mach_material is None or mach_ratio is None:
        return True
    own = base.material(base.mach_material).param("Ma")
    if math.isclose(own, mach_ratio, rel_tol=1e-12):
        return True
    return any(math.isclose(r, mach_ratio, rel_tol=1e-12) for r, _ in base.t_end_by_mach)


def auto_t_end(base: Case, resolved: Case, mach_ratio: float | None, cap: float = T_END_CAP) -> float:
    """``t_end: auto``: the case's end time where the paper ran this mach_ratio
    (:meth:`Case.default_t_end`), else ``min(valid_until, cap)``; never beyond
    the time the solution that scores ``resolved`` holds (:func:`valid_until`)."""
    t = base.default_t_end(mach_ratio) if paper_ran(base, mach_ratio) else cap
    return min(t, valid_until(resolved))


# --------------------------------------------------------------------------------------------
# The study
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Study:
    """A validated study. :meth:`runs` is its pure, deterministic expansion."""

    name: str
    path: str
    description: str
    extra_cases: dict[str, dict[str, Any]]
    groups: tuple[Group, ...]
    #: the study file's text as read (copied into the study directory); None if built in code
    text: str | None = None

    # --- expansion -----------------------------------------------------------------------

    def case(self, name: str) -> Case:
        return _cases.get(name, self.extra_cases)

    def _group_configs(self, g: Group, ctx: _Ctx) -> list[RunConfig]:
        """Every run configuration of group ``g`` in written order (cases, then axes), its
        exclusions applied; duplicates inside the group are kept."""
        at = (lambda key: f"{g.where}.{key}") if g.where else (lambda key: key)
        matched = [0] * len(g.exclude)
        out: list[RunConfig] = []
        for cname in g.cases:
            base = self.case(cname)
            for opts in g.combos():
                if "mach_ratio" in opts and opts["mach_ratio"] is not None and base.mach_material is None:
                    src = "axes" if "mach_ratio" in g.swept else "fixed"
                    raise ctx.error(f"{at(src)}.mach_ratio", f"got it for case {cname!r}, which has no material with a Mach number; "
                                    f"allowed: mach_ratio only for cases with mach_material (move {cname} to its own group)")
                try:
                    config0 = _cases.make_run(base, **opts)
                except ConfigError as err:
                    raise ctx.error(at("case"), f"{cname}: {err}") from None
                hits = [ri for ri, rule in enumerate(g.exclude) if _excluded(rule, config0)]
                for ri in hits:
                    matched[ri] += 1
                if hits:
                    continue
                t_end = self._t_end(g, base, config0, ctx, at)
                try:
                    out.append(_cases.make_run(base, **opts, t_end=t_end))
                except ConfigError as err:
                    raise ctx.error(at("case"), f"{cname}: {err}") from None
        for ri, n in enumerate(matched):
            if n == 0:
                raise ctx.error(f"{at('exclude')}[{ri}]", "matches no run of the group; "
                                "allowed: rules that match at least one combination (check the values)")
        return out

    @staticmethod
    def _t_end(g: Group, base: Case, config0: RunConfig, ctx: _Ctx, at) -> float:
        """The end time of a run of group ``g``: the group's number, or ``auto``."""
        if g.t_end != "auto":
            return float(g.t_end)
        cname = base.name
        try:
            t_end = auto_t_end(base, config0.case, config0.numerics.mach_ratio, g.t_end_cap)
        except ConfigError as err:
            raise ctx.error(at("t_end"), f"auto for case {cname}: {err}") from None
        if not t_end > 0:
            raise ctx.error(at("t_end"), f"auto for case {cname}: the exact solution holds only "
                            f"until t = {t_end:g}; allowed: give t_end as a number")
        return t_end

    @cached_property
    def _expanded(self) -> tuple[tuple[RunSpec, ...], dict[str, list[Any]], tuple[tuple[str, ...], ...]]:
        ctx = _Ctx(self.path)
        total = sum(g.size() for g in self.groups)
        if total > MAX_RUNS:
            raise ctx.error("groups", f"the study expands to {total} runs; allowed: at most {MAX_RUNS}")
        seen: dict[str, int] = {}
        configs: list[tuple[RunConfig, int]] = []
        swept: set[str] = set()
        group_ids: list[tuple[str, ...]] = []
        for gi, g in enumerate(self.groups):
            swept.update(g.swept)
            ids = []
            for config in self._group_configs(g, ctx):
                rid = config.run_id
                ids.append(rid)
                if rid not in seen:
                    seen[rid] = gi
                    configs.append((config, gi))
            group_ids.append(tuple(ids))
        # summary dimensions: 'case', then every swept option, plus any option whose value
        # differs between runs (so that no two runs share a summary cell), in Numerics order
        keys = ["case"] + [k for k in OPTION_KEYS
                           if k in swept or len({_hashable(getattr(c.numerics, k)) for c, _ in configs}) > 1]
        specs = []
        for config, gi in configs:
            specs.append(RunSpec(config=config, run_id=config.run_id, coords=coords_of(config, keys), group=gi))
        axes = {k: _sort_values(k, (s.coords[k] for s in specs)) for k in keys}
        return tuple(specs), axes, tuple(group_ids)

    def group_runs(self, label: str) -> list[RunSpec]:
        """Every run of the group named ``label``, in written order, including the runs an
        earlier group already holds (:meth:`runs` lists those once, under the earlier group).
        :class:`ConfigError` naming the groups when no group has that name."""
        labels = [g.label for g in self.groups]
        if label not in labels:
            raise ConfigError(f"{self.path}: no group named {label!r}; groups: {', '.join(map(repr, labels))}")
        by_id = {r.run_id: r for r in self._expanded[0]}
        return [by_id[rid] for rid in self._expanded[2][labels.index(label)]]

    def runs(self) -> list[RunSpec]:
        """Every run of the study: deterministic order (groups, cases, axes as written),
        duplicates removed by ``run_id`` (the first occurrence is kept)."""
        return list(self._expanded[0])

    @property
    def axes(self) -> dict[str, list[Any]]:
        """Summary dimensions: ``'case'`` first, then every swept option (and any option whose
        value differs between runs) in :class:`Numerics` field order; each with the sorted union
        of the values the runs have (NaN last for ``mach_ratio`` of cases without one)."""
        return {k: list(v) for k, v in self._expanded[1].items()}

    # --- (de)serialisation ---------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"name": self.name}
        if self.description:
            d["description"] = self.description
        if self.extra_cases:
            d["cases"] = {k: dict(v) for k, v in self.extra_cases.items()}
        d["groups"] = [g.to_dict() for g in self.groups]
        return d

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.to_dict(), sort_keys=False)

    @classmethod
    def from_dict(cls, data: Any, path: str = "<study>", text: str | None = None) -> "Study":
        """Validate a study given as plain data (what ``yaml.safe_load`` returns)."""
        ctx = _Ctx(str(path))
        ctx.keys(data, STUDY_KEYS, "", "a mapping with keys " + ", ".join(STUDY_KEYS))
        name = data.get("name")
        if not isinstance(name, str) or not _NAME_RE.match(name):
            raise ctx.error("name", f"got {_show(name)}; allowed: a name of letters, digits, '_', '-', '.', '+' "
                                    "(it names the results directory results/<name>)")
        description = data.get("description", "")
        if not isinstance(description, str):
            raise ctx.error("description", f"got {_show(description)}; allowed: a string")

        extra = _parse_extra_cases(data.get("cases") or {}, ctx)
        known = tuple(_cases.names()) + tuple(extra)

        defaults = {k: data[k] for k in DEFAULT_KEYS if k in data}
        if "groups" in data:
            stray = [k for k in ("case", "axes", "zip", "exclude") if k in data]
            if stray:
                raise ctx.error(stray[0], "not allowed at the top level together with groups; "
                                          "allowed at the top level with groups: fixed, t_end, t_end_cap (defaults)")
            raw_groups = data["groups"]
            if not isinstance(raw_groups, list) or not raw_groups:
                raise ctx.error("groups", f"got {_show(raw_groups)}; allowed: a non-empty list of groups")
            groups = tuple(_parse_group(g, defaults, known, ctx, f"groups[{i}]") for i, g in enumerate(raw_groups))
        else:
            single = {k: data[k] for k in GROUP_KEYS[1:] if k in data}
            if "case" not in single:
                raise ctx.error("case", f"missing; allowed: case: (one of {', '.join(known)}) or groups:")
            groups = (_parse_group(single, {}, known, ctx, ""),)
        study = cls(name=name, path=str(path), description=description, extra_cases=extra,
                    groups=groups, text=text)
        study.runs()  # expand now: every run configuration is validated before anything runs
        return study


def _parse_extra_cases(raw_cases: Any, ctx: _Ctx) -> dict[str, dict[str, Any]]:
    """A study's ``cases:`` mapping (case name to definition), each case validated by the
    solver of its dimension; the definitions as plain data."""
    extra: dict[str, dict[str, Any]] = {}
    if not isinstance(raw_cases, Mapping):
        raise ctx.error("cases", f"got {_show(raw_cases)}; allowed: a mapping of case name to case definition")
    for cname, cdef in raw_cases.items():
        loc = f"cases.{cname}"
        if not isinstance(cname, str) or not _NAME_RE.match(cname):
            raise ctx.error(loc, "allowed case names: letters, digits, '_', '-', '.', '+'")
        if cname in _cases.names():  # 1D and 2D built-ins: a user case may not shadow one
            raise ctx.error(loc, f"{cname!r} is a built-in case; allowed: a new name "
                                 f"(built-in: {', '.join(_cases.names())})")
        if not isinstance(cdef, Mapping):
            raise ctx.error(loc, f"got {_show(cdef)}; allowed: a case definition (materials, regions, t_end, spacing, mass)")
        try:
            case_from_dict(cname, cdef)
        except ConfigError as err:
            msg = str(err)
            raise ctx.error("", msg if msg.startswith(loc) else f"{loc}.{msg}") from None
        extra[cname] = _plain(cdef)
    return extra


def _hashable(v: Any) -> Any:
    return "<nan>" if isinstance(v, float) and math.isnan(v) else v


def _plain(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    return obj


def _safe_yaml(text: str, ctx: _Ctx) -> Any:
    """The data of a YAML text (``yaml.safe_load`` after the repeated-key check); one-line errors."""
    try:
        _check_unique_keys(text, ctx)
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else "YAML"
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise ctx.error(where, f"not valid YAML ({' '.join(str(problem).split())}); allowed: plain YAML "
                               "mappings, lists, strings and numbers (no tags)") from None
    return data


def loads_study(text: str, path: str = "<study>") -> Study:
    """Parse and validate a study from YAML text (``yaml.safe_load``; nothing is evaluated)."""
    ctx = _Ctx(str(path))
    data = _safe_yaml(text, ctx)
    if data is None:
        raise ctx.error("", "the study file is empty; allowed: a mapping with keys " + ", ".join(STUDY_KEYS))
    return Study.from_dict(data, path=str(path), text=text)


def _read(p: Path, what: str) -> str:
    try:
        return p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{p}: no such {what}") from None
    except (OSError, UnicodeDecodeError) as err:
        raise ConfigError(f"{p}: cannot read the {what} ({err.__class__.__name__}: {err})") from None


def load_study(path: str | os.PathLike) -> Study:
    """Load and validate a study file (safe YAML, strict). Raises :class:`ConfigError`."""
    p = Path(path)
    return loads_study(_read(p, "study file"), str(p))


def load_cases(path: str | os.PathLike) -> dict[str, dict[str, Any]]:
    """The user cases of a YAML file with a ``cases:`` mapping, for ``pipeline run --cases``
    and ``pipeline exact --cases``: a file of cases only, or a study file (only its ``cases:``
    is read, with the study loader's own checks and one-line errors). Raises :class:`ConfigError`."""
    p = Path(path)
    ctx = _Ctx(str(p))
    data = _safe_yaml(_read(p, "cases file"), ctx)
    if data is None:
        raise ctx.error("", "the file is empty; allowed: a mapping with a cases: mapping of case name to case definition")
    ctx.keys(data, STUDY_KEYS, "", "a mapping with a cases: key (a study file's keys allowed: "
                                   + ", ".join(STUDY_KEYS) + ")")
    if not data.get("cases"):
        raise ctx.error("cases", "missing or empty; allowed: a mapping of case name to case definition")
    return _parse_extra_cases(data["cases"], ctx)


def default_out(study: Study) -> Path:
    """``results/<study name>``: the study directory when ``--out`` is not given."""
    return Path("results") / study.name


def case_view(summary: "xr.Dataset", case: str) -> "xr.Dataset":
    """The problems of ``case`` in a summary (``pipeline.aggregate``), with ``mach_ratio`` as
    their dimension when the case has Mach ratios (``case_view(s, "test1").sel(mach_ratio=0.5)``),
    without it otherwise. Here beside :func:`problem_label`, which names the summary's
    problems, so that the figures read a summary without importing the aggregation."""
    import numpy as np

    idx = np.flatnonzero(summary["case"].values == case)
    if idx.size == 0:
        raise KeyError(f"case {case!r} is not in the summary; it has {sorted(set(summary['case'].values.tolist()))}")
    sub = summary.isel(problem=idx)
    if "mach_ratio" in sub.coords and np.all(np.isfinite(sub["mach_ratio"].values)):
        return sub.swap_dims(problem="mach_ratio").drop_vars("problem")
    return sub.isel(problem=0)
