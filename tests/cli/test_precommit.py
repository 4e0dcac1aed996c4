"""The pre-commit hooks (issue 15): `pre-commit try-repo` installs gmodsctl from this
repository into its own environment and runs `gmodsctl-check` on a temporary repository:
it passes a clean model and fails a broken one, naming file and line. Slow (it builds an
environment): run in CI's slow step."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from tests.conftest import ROOT

pytestmark = pytest.mark.slow


def git(*args: str, cwd: Path) -> None:
    subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True)


@pytest.mark.skipif(shutil.which("pre-commit") is None, reason="pre-commit not installed")
def test_check_hook_on_a_temporary_repository(tmp_path: Path) -> None:
    src = tmp_path / "gmodsctl"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(src)], check=True)
    # the working tree may hold uncommitted hook changes: test what is on disk
    shutil.copy(ROOT / ".pre-commit-hooks.yaml", src / ".pre-commit-hooks.yaml")
    git("add", "-A", cwd=src)
    git("-c", "user.email=t@t", "-c", "user.name=t", "commit", "-q", "--allow-empty", "-m",
        "hooks", cwd=src)
    repo = tmp_path / "models"
    repo.mkdir()
    git("init", "-q", cwd=repo)
    good = repo / "good.gmods"
    good.write_text("model good\ngoal Root and {\n    goal A\n}\n")
    bad = repo / "bad.gmods"
    bad.write_text("model bad\ngoal Root and {\n    goal A\n}\ntrigger go : A -> Nope\n")
    git("add", "-A", cwd=repo)
    env_home = {"PRE_COMMIT_HOME": str(tmp_path / "cache")}
    import os

    env = {**os.environ, **env_home}
    ok = subprocess.run(["pre-commit", "try-repo", str(src), "gmodsctl-check", "--files",
                         "good.gmods"], cwd=repo, capture_output=True, text=True, env=env)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    fail = subprocess.run(["pre-commit", "try-repo", str(src), "gmodsctl-check", "--files",
                           "bad.gmods"], cwd=repo, capture_output=True, text=True, env=env)
    assert fail.returncode == 1 and "bad.gmods:5:" in fail.stdout and "unknown-name" in \
        fail.stdout, fail.stdout
