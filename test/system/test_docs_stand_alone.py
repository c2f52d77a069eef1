"""The documentation stands alone: README.md stays short, every relative link in the Markdown
files resolves to a file of the repository, and no tracked file points outside it (a clone
has no ../shared or /work)."""

import re
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
README_MAX_LINES = 200
OUTSIDE = re.compile(r"\.\./shared|/work/|shared/(notes|paper)")
LINK = re.compile(r"\]\(([^)\s]+)\)")


def tracked_files():
    if not (REPO / ".git").exists():
        pytest.skip("not a git checkout (an installed copy): nothing to scan")
    # safe.directory: a checkout owned by another user (a container's bind mount) is still read;
    # any other git failure fails the test instead of skipping it
    done = subprocess.run(["git", "-c", f"safe.directory={REPO}", "-C", str(REPO), "ls-files", "-z"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    files = [REPO / name for name in done.stdout.split("\0") if name]
    assert files, "git ls-files listed nothing"
    return files


def markdown_files():
    return [REPO / "README.md", REPO / "DEVELOPERS.md", *sorted((REPO / "docs").glob("*.md")),
            REPO / "bench" / "README.md"]


def test_readme_is_short():
    lines = (REPO / "README.md").read_text().splitlines()
    assert len(lines) <= README_MAX_LINES, len(lines)


def test_no_tracked_file_points_outside_the_repository():
    this = Path(__file__).resolve()
    offenders = []
    for path in tracked_files():
        if path.resolve() == this or not path.is_file():
            continue
        try:
            text = path.read_text()
        except UnicodeDecodeError:  # binary (figures, results)
            continue
        for number, line in enumerate(text.splitlines(), 1):
            if OUTSIDE.search(line):
                offenders.append(f"{path.relative_to(REPO)}:{number}: {line.strip()}")
    assert not offenders, "\n".join(offenders)


@pytest.mark.parametrize("path", markdown_files(), ids=lambda p: str(p.relative_to(REPO)))
def test_relative_links_resolve_inside_the_repository(path):
    for target in LINK.findall(path.read_text()):
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            continue  # a URL or an anchor
        resolved = (path.parent / target.split("#")[0]).resolve()
        assert resolved.is_relative_to(REPO), f"{path.name} links outside the repository: {target}"
        assert resolved.exists(), f"{path.name} links to a missing file: {target}"
