"""``pipeline run CASE [options]``: one solver run, written as a Run dataset.

Every run option is a flag generated from a :class:`pipeline.config.Numerics` field
(``--alpha-p`` for ``alpha_p``; its help text and default come from the field), so a new option
is one field and nothing here. Flags left unset take the field's default.

``--cases FILE`` runs a case of one's own: FILE is a YAML file with a ``cases:`` mapping in
the form of a study's (a study file works too; :func:`pipeline.study.load_cases`).

Every option is validated before anything runs (a bad cases file, unknown case or scheme, negative alpha,
refine 0, an unwritable ``--out``, a run whose estimated memory exceeds the memory available or
``--max-memory``, :mod:`pipeline.memory`): a bad one is one line on stderr and exit code 2, and
no file is written. ``--checkpoint-dir DIR`` (2D) writes a checkpoint at every snapshot and
resumes from one found there. The dataset is written atomically (:func:`pipeline.io.write_dataset`). A run
that blows up is a result: its dataset is written with ``status = failed``, the reason goes to
stderr on one line, and the exit code is 1.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from ..cases import names
from ..config import ConfigError, Numerics

#: Python type of a flag, from the field's annotation
_TYPES = {"str": str, "float": float, "float | None": float, "int": int}


def option_help(f: dataclasses.Field) -> str:
    """The help text of a Numerics field's flag: what it is, its choices, its default."""
    meta = f.metadata
    text = meta.get("help", f.name)
    if meta.get("choices"):
        text += f": one of {', '.join(meta['choices'])}"
    default = meta.get("unset", "") if f.default is None else f"{f.default:g}" if isinstance(f.default, float) else f.default
    return f"{text} (default {default})"


def add_numerics_flags(p: argparse.ArgumentParser) -> None:
    """One ``--flag`` per :class:`Numerics` field, each ``default=None`` (the field's own
    default then applies, in one place: pipeline/config.py)."""
    group = p.add_argument_group("run options (pipeline.config.Numerics)")
    for f in dataclasses.fields(Numerics):
        group.add_argument(f"--{f.name.replace('_', '-')}", dest=f.name, type=_TYPES[str(f.type)],
                           default=None, help=option_help(f))


def add_cases_flag(p: argparse.ArgumentParser) -> None:
    """``--cases FILE``: user cases from a YAML file with a ``cases:`` mapping (a study file too)."""
    p.add_argument("--cases", default=None, metavar="FILE",
                   help="YAML file with a cases: mapping (a study file works too) defining CASE, "
                        "in the form of a study's cases (docs/sweep.md)")


def add_memory_flag(p: argparse.ArgumentParser) -> None:
    """``--max-memory SIZE``: the memory a run may use (default: the memory available now)."""
    p.add_argument("--max-memory", default=None, metavar="SIZE",
                   help="refuse a run whose estimated peak memory exceeds SIZE (e.g. 64GiB, 500MB; "
                        "default: the memory available now); raise it on a bigger machine")


def user_cases(path: str | None) -> dict | None:
    """The cases of ``--cases FILE`` (:func:`pipeline.study.load_cases`), or None without it."""
    if path is None:
        return None
    from ..study import load_cases

    return load_cases(path)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("case", help=f"case name ({', '.join(names())}, or a case of --cases FILE)")
    add_cases_flag(p)
    add_numerics_flags(p)
    p.add_argument("--out", default=None, help="output file (default results/runs/<run_id>.nc)")
    p.add_argument("--threads", type=int, default=None, metavar="N",
                   help="threads of one run (2D solver; default every core); the result does not depend on it")
    p.add_argument("--checkpoint-dir", default=None, metavar="DIR",
                   help="2D solver: write a checkpoint at every snapshot in DIR and resume from one if present")
    p.add_argument("--low-memory", action="store_true", default=None,
                   help="2D solver: keep no kernel values in the neighbour list (8 bytes per list entry, "
                        "about 360 per particle, fewer; the same result, slower: docs/solver.md)")
    add_memory_flag(p)
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="progress bar (default: when stderr is a terminal and the run is long)")


def main(args: argparse.Namespace) -> int:
    from .. import cases, memory, registry
    from ..io import check_writable, write_dataset

    config = cases.make_run(args.case, user_cases(args.cases), **{name: getattr(args, name) for name in Numerics.field_names()})
    out = Path(args.out) if args.out else Path("results", "runs", f"{config.run_id}.nc")
    memory.check(config, args.max_memory, low_memory=bool(args.low_memory))  # before anything is allocated (a typo of a huge case)
    check_writable(out, create_parents=True)

    # imports numba: only after the input is known good; an explicit checkpoint directory
    # always checkpoints (at every snapshot)
    ds = registry.run(config, progress=args.progress, threads=args.threads, checkpoint_dir=args.checkpoint_dir,
                      checkpoint=True if args.checkpoint_dir is not None else None,
                      low_memory=args.low_memory)
    try:
        path = write_dataset(ds, out)
    except OSError as err:  # the probe passed but the write did not (disk full, race)
        raise ConfigError(f"cannot write {str(out)!r}: {err.strerror or err}") from None
    status = ds.attrs["status"]
    print(f"{path}: status {status}, wall time {ds.attrs['wall_time_s']:.2f} s")
    if status != "ok":
        sys.stderr.write(f"pipeline run: run failed: {ds.attrs['failure']}\n")
        return 1
    return 0
