"""The shape the code keeps (docs/architecture.md): short functions, short kernel signatures.

Parsed with ``ast`` (nothing is imported): every function of ``pipeline/`` is at most
:data:`MAX_LINES` lines without its docstring, and every ``@njit`` function takes at most
:data:`MAX_ARGS` arguments (longer lists are grouped into namedtuples of arrays).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PIPELINE = Path(__file__).resolve().parents[1] / "pipeline"
MAX_LINES = 80
MAX_ARGS = 12


def _functions():
    for path in sorted(PIPELINE.rglob("*.py")):
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                yield path.relative_to(PIPELINE.parent), node


def body_lines(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """Lines from ``def`` to the function's last line, less its docstring's lines (the
    decorators are not counted)."""
    total = fn.end_lineno - fn.lineno + 1
    first = fn.body[0]
    if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and isinstance(first.value.value, str):
        total -= first.end_lineno - first.lineno + 1
    return total


def _is_njit(fn) -> bool:
    for dec in fn.decorator_list:
        target = dec.func if isinstance(dec, ast.Call) else dec
        name = target.attr if isinstance(target, ast.Attribute) else getattr(target, "id", "")
        if name in ("njit", "jit", "generated_jit"):
            return True
    return False


def _n_args(fn) -> int:
    a = fn.args
    return len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs) + bool(a.vararg) + bool(a.kwarg)


def test_the_counters_count_what_they_say():
    """The measures on functions written here, counted by hand."""
    src = (
        "@njit(cache=True)\n"
        "def f(a, b, *c, d=1, **e):\n"
        '    """Doc\n'
        '    string."""\n'
        "    x = 1\n"
        "    return x\n"
    )
    fn = ast.parse(src).body[0]
    assert body_lines(fn) == 3  # the def line and two statements; the two docstring lines are not counted
    assert _is_njit(fn) and _n_args(fn) == 5  # a, b, *c, d, **e
    plain = ast.parse("def g(x):\n    return x\n").body[0]
    assert body_lines(plain) == 2 and not _is_njit(plain)


def test_every_function_is_at_most_80_lines_without_its_docstring():
    long = [f"{path}:{fn.lineno} {fn.name} ({body_lines(fn)} lines)" for path, fn in _functions()
            if body_lines(fn) > MAX_LINES]
    assert not long, "split these functions: " + "; ".join(long)


def test_every_jitted_function_takes_at_most_12_arguments():
    wide = [f"{path}:{fn.lineno} {fn.name} ({_n_args(fn)} arguments)" for path, fn in _functions()
            if _is_njit(fn) and _n_args(fn) > MAX_ARGS]
    assert not wide, "group these arguments into namedtuples: " + "; ".join(wide)


@pytest.mark.parametrize("module", ["registry", "variables", "provenance", "config", "study", "cases"])
def test_the_python_layers_import_no_numba_kernels_at_import_time(module):
    """Parsing configurations and studies (and the registry's lookups) must not import the
    Numba layer: the registry names its solvers as strings, imported on first use."""
    tree = ast.parse((PIPELINE / f"{module}.py").read_text())
    names: list[str] = []
    for node in tree.body:  # module level only: imports inside functions are lazy
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            names += [node.module or ""] + [f"{node.module or ''}.{a.name}".lstrip(".") for a in node.names]
    kernels = ("sph", "sph1d", "sph2d", "solver", "numba")  # the Numba layers and the solvers
    heavy = [x for x in names if x.split(".")[0] in kernels + ("oned", "twod", "pipeline")
             and any(p in kernels for p in x.split("."))]
    assert not heavy, heavy


def _modules() -> set[str]:
    """The top-level modules (``name.py``) and packages (``name/``) of pipeline/."""
    out = set()
    for p in PIPELINE.iterdir():
        if p.suffix == ".py" and p.name not in ("__init__.py", "__main__.py"):
            out.add(p.name)
        elif p.is_dir() and (p / "__init__.py").is_file():
            out.add(p.name + "/")
    return out


def test_the_readme_layout_lists_exactly_the_modules_of_the_tree():
    """README "Layout of the code": one line per top-level module or package of pipeline/."""
    text = (PIPELINE.parent / "README.md").read_text()
    block = text.split("## Layout of the code", 1)[1].split("```")[1]
    listed = {line.split()[0] for line in block.splitlines() if line.startswith("  ") and line.strip()}
    assert listed == _modules(), f"README lists {sorted(listed - _modules())} that do not exist; " \
                                 f"misses {sorted(_modules() - listed)}"


def test_the_architecture_page_names_every_module():
    text = (PIPELINE.parent / "docs" / "architecture.md").read_text()
    missing = [m for m in sorted(_modules()) if f"`pipeline/{m}`" not in text]
    assert not missing, f"docs/architecture.md does not describe {missing}"
