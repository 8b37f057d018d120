"""The repository stands on its own: no path outside it, working links, a licence and a citation.

A user's clone has nothing beside it: no tracked file may point at a directory next to the
repository or at an absolute development path, every relative link of the Markdown pages must
reach a tracked file (and every in-page anchor a heading), and the licence and citation files
must agree with ``pyproject.toml``.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]

# written in pieces so that this file does not name them itself
FORBIDDEN = ("../" + "shared", "/" + "work/")
# wording about how the code was written, which has no place in a user's repository
AUTHORSHIP = ("the " + "lead's", "(the " + "lead", "other " + "helpers", "helpers" + "' work",
              "brief" + "'s", "/" + "briefs/")

PAPER_TITLE = "On the derivation of SPH schemes for shocks through inhomogeneous media"
PAPER_AUTHORS = ("Zisis", "van der Linden", "Giannopapa", "Koren")


def tracked_files() -> list[Path]:
    """Files under version control (a checkout without git, e.g. an sdist, skips these tests)."""
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    return [ROOT / p for p in out.stdout.decode().split("\0") if p]


def _rel(path: Path) -> str:
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


def _text(path: Path) -> str | None:
    try:
        data = path.read_bytes()
    except OSError:  # listed but deleted in the work tree
        return None
    if b"\0" in data[:4096]:
        return None  # binary
    return data.decode("utf-8", errors="replace")


def _hits(needles: tuple[str, ...], paths: list[Path] | None = None) -> list[str]:
    """``file:line: text`` of every line of a text file that contains one of ``needles``."""
    hits = []
    for path in tracked_files() if paths is None else paths:
        text = _text(path)
        if text is None:
            continue
        for n, line in enumerate(text.splitlines(), 1):
            low = line.lower()
            if any(needle.lower() in low for needle in needles):
                hits.append(f"{_rel(path)}:{n}: {line.strip()[:120]}")
    return hits


def test_no_tracked_file_names_a_path_outside_the_repository():
    hits = _hits(FORBIDDEN)
    assert not hits, "paths outside the repository (cite docs/equations.md, docs/datasets.md, " \
                     "docs/architecture.md or the paper by authors and title):\n" + "\n".join(hits)


def test_no_wording_about_who_wrote_what():
    hits = _hits(AUTHORSHIP)
    assert not hits, "wording about how the code was written:\n" + "\n".join(hits)


# citations of a specification the repository does not contain (cite docs/equations.md instead)
SPEC_CITATION = ("spec" + " \u00a7",)
#: TEMPORARY: files edited on other branches while the citations were replaced; they still cite
#: the specification. Empty this tuple once those branches are merged and their citations fixed.
SPEC_CITATION_ALLOWED_FOR_NOW: tuple[str, ...] = ()  # every file cites docs/equations.md now


def _spec_allowed(rel: str) -> bool:
    from fnmatch import fnmatch

    return any(rel.startswith(p) if p.endswith("/") else fnmatch(rel, p)
               for p in SPEC_CITATION_ALLOWED_FOR_NOW)


def test_no_tracked_file_cites_the_specification_by_section():
    paths = [p for p in tracked_files() if not _spec_allowed(_rel(p))]
    hits = _hits(SPEC_CITATION, paths)
    assert not hits, "cite the section of docs/equations.md that states it, not a specification " \
                     "the repository does not contain:\n" + "\n".join(hits)


def test_the_specification_scan_reports_a_planted_citation(tmp_path):
    planted = tmp_path / "x.py"
    planted.write_text("# fine\n# as in " + SPEC_CITATION[0].upper() + "2\n")
    hits = _hits(SPEC_CITATION, [planted])
    assert len(hits) == 1 and hits[0].startswith(f"{planted}:2:")
    assert not _spec_allowed("pipeline/sph2d/rates.py") and not _spec_allowed("studies/paper.yaml")


def test_the_scan_sees_every_kind_of_tracked_text_file(tmp_path):
    """The scan is not vacuous: it reads Python, Markdown, YAML and TOML files, and it reports a
    planted forbidden path (any case) with its line, but not inside a binary file."""
    suffixes = {p.suffix for p in tracked_files() if _text(p) is not None}
    assert {".py", ".md", ".yaml", ".toml"} <= suffixes
    planted = tmp_path / "x.md"
    planted.write_text("fine\nsee " + FORBIDDEN[0].upper() + "/spec/physics.md\n")
    binary = tmp_path / "x.bin"
    binary.write_bytes(b"\0\0" + FORBIDDEN[0].encode())
    hits = _hits(FORBIDDEN, [planted, binary])
    assert len(hits) == 1 and hits[0].startswith(f"{planted}:2:")


# --------------------------------------------------------------------------------------------
# Markdown links
# --------------------------------------------------------------------------------------------

_LINK = re.compile(r"(?<!!)\[[^\]]*\]\(([^)\s]+)\)")


def _slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"`", "", heading.strip().lower())
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def _anchors(text: str) -> set[str]:
    out, fence = set(), False
    for line in text.splitlines():
        if line.startswith("```"):
            fence = not fence
        elif not fence and line.startswith("#"):
            out.add(_slug(line.lstrip("#")))
    return out


def _links(text: str) -> list[str]:
    body = re.sub(r"```.*?```", "", text, flags=re.S)
    body = re.sub(r"`[^`\n]*`", "", body)
    return _LINK.findall(body)


def test_every_relative_link_and_anchor_of_the_markdown_pages_resolves():
    files = tracked_files()
    tracked = {p.resolve() for p in files}
    pages = [p for p in files if p.suffix == ".md" and p.exists()]
    assert any(p.name == "README.md" for p in pages)
    bad = []
    for page in pages:
        text = page.read_text()
        for target in _links(text):
            if re.match(r"[a-z]+:", target):  # http:, https:, mailto:
                continue
            path, _, anchor = target.partition("#")
            dest = (page.parent / path).resolve() if path else page.resolve()
            if dest not in tracked:
                bad.append(f"{page.relative_to(ROOT)}: {target} (no such tracked file)")
            elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest.read_text()):
                bad.append(f"{page.relative_to(ROOT)}: {target} (no such heading)")
    assert not bad, "broken links:\n" + "\n".join(bad)


def test_markdown_table_rows_keep_their_column_count():
    """A pipe inside a code span splits a GitHub table cell unless escaped as ``\\|``."""
    bad = []
    for page in (p for p in tracked_files() if p.suffix == ".md" and p.exists()):
        cols, fence = None, False
        for n, line in enumerate(page.read_text().splitlines(), 1):
            if line.startswith("```"):
                fence = not fence
            if fence or not line.startswith("|"):
                cols = None
                continue
            k = len(re.split(r"(?<!\\)\|", line.strip())) - 2
            if cols is None:
                cols = k
            elif k != cols:
                bad.append(f"{page.relative_to(ROOT)}:{n}: {k} cells, the table has {cols}")
    assert not bad, "\n".join(bad)


def test_slug_follows_github_rules():
    assert _slug(" Rates: density, velocity, energy, smoothing length") == \
        "rates-density-velocity-energy-smoothing-length"
    assert _slug("Cases, layouts and particle counts") == "cases-layouts-and-particle-counts"
    assert _slug("What the studies show (this machine, the paper's resolution and `dt`)") == \
        "what-the-studies-show-this-machine-the-papers-resolution-and-dt"


# --------------------------------------------------------------------------------------------
# Licence and citation
# --------------------------------------------------------------------------------------------


def _pyproject() -> dict:
    text = (ROOT / "pyproject.toml").read_text()
    if sys.version_info >= (3, 11):
        import tomllib

        return tomllib.loads(text)["project"]
    # Python 3.10: the two keys read here are plain one-line strings
    project = text.split("[project]", 1)[1].split("\n[", 1)[0]
    return {k: re.search(rf'^{k}\s*=\s*"([^"]*)"', project, re.M).group(1) for k in ("version", "license")}


def test_licence_is_the_mit_text_pyproject_declares():
    project = _pyproject()
    assert project["license"] == "MIT"
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("MIT License\n")
    assert "Copyright (c) 2026 The sph-shock-pipeline authors" in text
    # the MIT grant and disclaimer, word for word in their key sentences
    assert "Permission is hereby granted, free of charge, to any person obtaining a copy" in text
    assert "The above copyright notice and this permission notice shall be included in all" in text
    assert 'THE SOFTWARE IS PROVIDED "AS IS", WITHOUT WARRANTY OF ANY KIND' in text


def test_citation_file_is_valid_cff_for_this_version_with_the_paper_as_reference():
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    # the keys CFF 1.2.0 requires at the top level and in a reference
    for key in ("cff-version", "message", "title", "authors"):
        assert cff.get(key), f"CITATION.cff: missing {key}"
    assert cff["cff-version"] == "1.2.0"
    assert cff["type"] == "software"
    project = _pyproject()
    assert str(cff["version"]) == project["version"], "CITATION.cff version differs from pyproject.toml"
    assert cff["license"] == project["license"]
    for person in cff["authors"]:
        assert person.get("name") or person.get("family-names"), person
    refs = list(cff.get("references", [])) + ([cff["preferred-citation"]] if "preferred-citation" in cff else [])
    papers = [r for r in refs if r.get("title") == PAPER_TITLE]
    assert len(papers) == 1, f"CITATION.cff: the paper {PAPER_TITLE!r} is not cited"
    paper = papers[0]
    assert paper.get("type") and paper.get("authors")
    assert tuple(a["family-names"] for a in paper["authors"]) == PAPER_AUTHORS


def test_readme_says_how_to_cite_the_software_and_the_paper():
    readme = (ROOT / "README.md").read_text()
    assert "## Citing" in readme
    section = readme.split("## Citing", 1)[1].split("\n## ", 1)[0]
    assert "CITATION.cff" in section and "LICENSE" in section
    flat = " ".join(section.replace(">", " ").split())
    assert PAPER_TITLE in flat
    for name in PAPER_AUTHORS:
        assert name in flat
