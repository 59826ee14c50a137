"""The docs' relative links lead somewhere: every linked file exists and every #anchor is a heading of its target.

Sections move between README.md and the folder READMEs as the project grows; this catches a link left pointing at
a section that moved."""

import re
from functools import lru_cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = sorted(
    [ROOT / "README.md"]
    + [p for folder in ("conf", "herlab", "analysis", "benchmarks", "sweeps", "results") for p in (ROOT / folder).rglob("*.md")]
)
LINK = re.compile(r"\]\(([^)\s]+)\)")
FENCE = re.compile(r"^```.*?^```", re.S | re.M)


def github_anchor(heading: str) -> str:
    """GitHub's anchor of a heading: lowercase, punctuation dropped (hyphens and underscores kept), spaces to hyphens."""
    text = re.sub(r"[`*]", "", heading.strip().lower())
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


@lru_cache(maxsize=None)  # many links lead to the same few files: read and parse each once
def anchors(path: Path) -> frozenset:
    found = set()
    for line in FENCE.sub("", path.read_text()).splitlines():
        match = re.match(r"#+\s+(.*)", line)
        if match:
            found.add(github_anchor(match.group(1)))
    return frozenset(found)


def relative_links(path: Path):
    for target in LINK.findall(FENCE.sub("", path.read_text())):
        if re.match(r"[a-z]+:", target):
            continue
        yield target


def test_anchor_follows_github():
    assert github_anchor("Resume, extension and failures") == "resume-extension-and-failures"
    assert github_anchor("Top-level values: budgets, algorithm defaults") == "top-level-values-budgets-algorithm-defaults"
    assert github_anchor("`bitflip` on n bits") == "bitflip-on-n-bits"


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_resolve(doc):
    broken = []
    for target in relative_links(doc):
        file_part, _, anchor = target.partition("#")
        linked = (doc.parent / file_part).resolve() if file_part else doc
        if not linked.exists():
            broken.append(f"{target}: no file {linked}")
        elif anchor and linked.suffix == ".md" and anchor not in anchors(linked):
            broken.append(f"{target}: no heading #{anchor} in {linked.relative_to(ROOT)}")
    assert not broken, "\n".join(broken)
