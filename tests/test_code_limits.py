"""The code-shape limits of the project (issue 8), checked on the source with ``ast``:

- no jitted function (``@njit``/``@jit``) in ``pipeline/`` takes more than 12 arguments (group
  them in the namedtuples of ``pipeline/sph/state.py``);
- no function in ``pipeline/`` is longer than 80 lines, its docstring excluded (from its ``def``
  line to its last line, decorators not counted).

``KNOWN_LONG`` lists the functions still over the limit when this test was written, each being
split under the same issue; the list is exact (an entry that is no longer long is reported, so
it is removed when its function is split).
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAX_JIT_ARGS = 12
MAX_LINES = 80
#: (file relative to the repository, function name) still over MAX_LINES
KNOWN_LONG = {
    ("pipeline/aggregate.py", "report_markdown"),
    ("pipeline/exact/riemann.py", "solve_states"),
    ("pipeline/figures.py", "beyond_momentum"),
    ("pipeline/study.py", "_parse_group"),
}


def _functions():
    for path in sorted((ROOT / "pipeline").rglob("*.py")):
        tree = ast.parse(path.read_text(), filename=str(path))
        rel = path.relative_to(ROOT).as_posix()
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                yield rel, node


def _length(node: ast.FunctionDef) -> int:
    n = node.end_lineno - node.lineno + 1
    if ast.get_docstring(node, clean=False) is not None:
        doc = node.body[0]
        n -= doc.end_lineno - doc.lineno + 1
    return n


def _jitted(node: ast.FunctionDef) -> bool:
    for dec in node.decorator_list:
        target = dec.func if isinstance(dec, ast.Call) else dec
        name = target.attr if isinstance(target, ast.Attribute) else getattr(target, "id", "")
        if name in ("njit", "jit"):
            return True
    return False


def _nargs(node: ast.FunctionDef) -> int:
    a = node.args
    return len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs) + (a.vararg is not None) + (a.kwarg is not None)


def test_the_counters_count():
    """The counting rules on a hand-written example: 3 body lines after a 2-line docstring,
    a jitted function with 13 arguments."""
    src = ('from numba import njit\n'
           '@njit(cache=True)\n'
           'def f(a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12):\n'
           '    """Two\n    lines."""\n'
           '    x = 1\n'
           '    return x\n')
    node = ast.parse(src).body[1]
    assert _length(node) == 3  # def line + two statements
    assert _jitted(node) and _nargs(node) == 13


def test_no_jitted_function_takes_more_than_12_arguments():
    bad = [f"{rel}:{node.lineno} {node.name} ({_nargs(node)} arguments)"
           for rel, node in _functions() if _jitted(node) and _nargs(node) > MAX_JIT_ARGS]
    assert not bad, f"jitted functions with more than {MAX_JIT_ARGS} arguments: {bad}"


def test_no_function_is_longer_than_80_lines():
    long = {(rel, node.name): _length(node) for rel, node in _functions() if _length(node) > MAX_LINES}
    new = sorted(f"{rel} {name} ({n} lines)" for (rel, name), n in long.items() if (rel, name) not in KNOWN_LONG)
    assert not new, f"functions longer than {MAX_LINES} lines without their docstring: {new}"
    fixed = sorted(f"{rel} {name}" for rel, name in KNOWN_LONG if (rel, name) not in long)
    assert not fixed, f"no longer over {MAX_LINES} lines (or gone): remove from KNOWN_LONG: {fixed}"
