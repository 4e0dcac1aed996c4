"""Every relative link in README, ARCHITECTURE and docs/ resolves to a file or folder in
the repository (no link to something git ignores or nobody committed)."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from tests.conftest import ROOT

LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def test_relative_links_resolve_to_committed_files() -> None:
    listed = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True)
    if listed.returncode != 0:
        pytest.skip("not a git checkout")
    tracked = set(listed.stdout.split("\n"))
    tracked_dirs = {str(p) for f in tracked for p in Path(f).parents}
    files = [ROOT / "README.md", ROOT / "ARCHITECTURE.md", *sorted((ROOT / "docs").glob("*.md"))]
    bad = []
    for f in files:
        for m in LINK.finditer(f.read_text(encoding="utf-8")):
            link = m.group(1).split("#")[0]
            if not link or re.match(r"^[a-z][a-z0-9+.-]*:", link):
                continue
            target = (f.parent / link).resolve()
            rel = str(target.relative_to(ROOT.resolve())) if target.is_relative_to(
                ROOT.resolve()) else None
            if rel is None or not target.exists() or (rel not in tracked and
                                                      rel not in tracked_dirs):
                bad.append(f"{f.relative_to(ROOT)}: {m.group(1)}")
    assert not bad, bad


def test_readme_model_sketch_checks() -> None:
    """The model in README's "A model, in short" parses and has no check errors."""
    from gmodsctl.check.lint import lint_text

    text = (ROOT / "README.md").read_text(encoding="utf-8")
    block = text[text.index("A model, in short"):].split("```")[1]
    result = lint_text(block, "README.md")
    assert result.model is not None and result.model.properties
    assert result.errors == 0, result.diagnostics
