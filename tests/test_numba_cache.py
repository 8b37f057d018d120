"""The Numba cache keyed on the sources (pipeline/numba_cache.py): an edit of a jitted helper in
one file reaches its cached callers in another, whether or not make is used."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

from pipeline import numba_cache

ROOT = Path(__file__).resolve().parents[1]

HELPER = "from numba import njit\n\n\n@njit(cache=True)\ndef f():\n    return {value}\n"
CALLER = "from numba import njit\n\nfrom pkg.helper import f\n\n\n@njit(cache=True)\ndef g():\n    return f()\n"


def _package(tmp_path: Path) -> Path:
    pkg = tmp_path / "src" / "pkg"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "helper.py").write_text(HELPER.format(value=1))
    (pkg / "caller.py").write_text(CALLER)
    plain = tmp_path / "src" / "plain"  # a directory without jitted functions
    plain.mkdir()
    (plain / "notes.py").write_text("X = 1\n")
    return pkg


def _edit_helper(pkg: Path, value: int) -> None:
    path = pkg / "helper.py"
    before = path.stat().st_mtime_ns
    path.write_text(HELPER.format(value=value))
    os.utime(path, ns=(before + 10**9, before + 10**9))  # a new time stamp, as any edit has


def _call_g(pkg: Path, cache: Path, keyed: bool) -> int:
    """``pkg.caller.g()`` in a fresh process with ``NUMBA_CACHE_DIR=cache``, keyed or plain."""
    script = textwrap.dedent(f"""
        import os, sys
        sys.path.insert(0, {str(pkg.parent)!r})
        if {keyed!r}:
            from pipeline.numba_cache import configure
            configure(package={str(pkg)!r})
        from pkg.caller import g
        print(g())
    """)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    env.pop(numba_cache.MARK, None)
    env["PYTHONPATH"] = str(ROOT)
    out = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True,
                         check=True)
    return int(out.stdout.split()[-1])


def test_an_edited_helper_reaches_its_cached_caller(tmp_path):
    pkg = _package(tmp_path)
    plain, keyed = tmp_path / "plain-cache", tmp_path / "keyed-cache"
    assert _call_g(pkg, plain, keyed=False) == 1
    assert _call_g(pkg, keyed, keyed=True) == 1
    _edit_helper(pkg, 2)
    # Numba's own cache keys g on caller.py only, so g still runs the f it compiled in: the
    # limitation this module exists for (if a Numba release fixes it, the module can go)
    assert _call_g(pkg, plain, keyed=False) == 1
    assert _call_g(pkg, keyed, keyed=True) == 2
    # back to the first source: its cache directory is found again, and still right
    _edit_helper(pkg, 1)
    assert _call_g(pkg, keyed, keyed=True) == 1
    ours = numba_cache.keyed_dir(ROOT / "pipeline", {}).name  # the subprocess imported pipeline too
    assert len([p for p in keyed.iterdir() if p.name.startswith(numba_cache.PREFIX) and p.name != ours]) == 2


def test_the_key_follows_the_numba_layer_only(tmp_path):
    pkg = _package(tmp_path)
    env = {"NUMBA_CACHE_DIR": str(tmp_path / "root")}
    first = numba_cache.keyed_dir(pkg, env)
    assert first.parent == tmp_path / "root" and first.name.startswith(numba_cache.PREFIX)
    (pkg / "state.py").write_text("CODES = (1, 2)\n")  # no njit, but beside jitted files
    second = numba_cache.keyed_dir(pkg, env)
    assert second != first
    (pkg.parent / "plain" / "notes.py").write_text("X = 2\n")  # a directory without njit
    (pkg / "sub").mkdir()
    (pkg / "sub" / "cli.py").write_text("print('hello')\n")
    assert numba_cache.keyed_dir(pkg, env) == second


def test_a_child_process_rekeys_under_the_same_root(tmp_path):
    pkg = _package(tmp_path)
    env = {"NUMBA_CACHE_DIR": str(tmp_path / "root")}
    path = numba_cache.configure(pkg, env)
    assert env["NUMBA_CACHE_DIR"] == str(path) and path.is_dir()
    # a child inherits the keyed directory: it keys again under the same root, not inside it
    child = dict(env)
    _edit_helper(pkg, 3)
    again = numba_cache.configure(pkg, child)
    assert again.parent == tmp_path / "root" and again != path
    # a user's own NUMBA_CACHE_DIR (no mark) is the root
    assert numba_cache.keyed_dir(pkg, {"NUMBA_CACHE_DIR": str(path)}).parent == path


def test_old_keyed_directories_are_pruned(tmp_path):
    pkg = _package(tmp_path)
    root = tmp_path / "root"
    made = []
    for value in range(numba_cache.KEEP + 2):
        _edit_helper(pkg, value + 10)
        made.append(numba_cache.configure(pkg, {"NUMBA_CACHE_DIR": str(root)}))
        stamp = 10**9 * (value + 1)
        os.utime(made[-1], ns=(stamp, stamp))  # made in this order
    left = sorted(p for p in root.iterdir())
    assert left == sorted(made[-numba_cache.KEEP:])


def test_the_package_sets_the_keyed_directory_on_import():
    env = dict(os.environ)
    env.pop("NUMBA_CACHE_DIR", None)
    env.pop(numba_cache.MARK, None)
    out = subprocess.run([sys.executable, "-c", "import pipeline, numba; print(numba.config.CACHE_DIR)"],
                         env=env, capture_output=True, text=True, check=True, cwd=ROOT)
    expected = numba_cache.keyed_dir(ROOT / "pipeline", {})
    assert Path(out.stdout.strip()) == expected


def test_the_numba_layer_holds_every_jitted_function_of_the_package():
    """The key covers the directories of :func:`pipeline.numba_cache.numba_layer` only, so a
    jitted function outside them would run stale after an edit. Import every module of the
    package and find each Numba dispatcher (however it was made: decorator or call): its file's
    directory is in the layer. And the package's own top-level modules (the cluster, the sweep,
    the configuration) are not, since none of them jits anything."""
    import importlib
    import inspect
    import pkgutil

    import pipeline
    from numba.core.dispatcher import Dispatcher

    package = Path(pipeline.__file__).resolve().parent
    layer = numba_cache.numba_layer({p: p.read_bytes() for p in package.rglob("*.py")})
    found = set()
    for info in pkgutil.walk_packages(pipeline.__path__, "pipeline."):
        if info.name.startswith("pipeline.__main__"):
            continue
        module = importlib.import_module(info.name)
        for obj in vars(module).values():
            if isinstance(obj, Dispatcher):
                found.add(Path(inspect.getfile(obj.py_func)).resolve().parent)
    assert found, "no Numba dispatcher found: the scan is broken"
    assert found <= layer, sorted(str(p) for p in found - layer)
    assert package not in layer
