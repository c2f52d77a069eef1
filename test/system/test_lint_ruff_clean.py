"""The repository passes its linter: ``ruff check`` with the repository's ``ruff.toml``
(pycodestyle errors and warnings, pyflakes; lines up to 100 characters, tests exempt from the
line length), as ros2's packages run flake8 in their tests. Where ruff is not installed (a
workspace built against an apt install without it), the check is skipped and named in the run's
summary."""

import subprocess
import sys

import pytest

from conftest import REPO


def test_ruff_finds_nothing():
    pytest.importorskip("ruff", reason="ruff is not installed here (requirements.txt has it)")
    done = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", str(REPO)],
                          cwd=REPO, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-6000:] + done.stderr[-2000:]


def test_ruff_sees_a_planted_error(tmp_path):
    pytest.importorskip("ruff", reason="ruff is not installed here (requirements.txt has it)")
    bad = tmp_path / "planted.py"
    bad.write_text("import os\nx = 1" + " " * 120 + "\n")
    done = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "--config",
                           str(REPO / "ruff.toml"), str(bad)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 1 and "F401" in done.stdout and "E501" in done.stdout, done.stdout
