"""Every test starts the package's console scripts through ``conftest.executable`` (which finds a
colcon install as well as ``.venv/bin``), never next to ``sys.executable``: under ``colcon test``
the scripts are in ``<prefix>/lib/ddarm_idic``, not beside the Python that runs pytest (three test
files that did so failed with FileNotFoundError there)."""

from conftest import REPO

#: the two places that mean the running Python's bin directory on purpose: conftest's fallback
#: for `make test` and the colcon layout test's venv (it builds with that venv's colcon)
ALLOWED = {"conftest.py", "test_colcon_layout.py"}


def test_no_test_looks_for_scripts_beside_sys_executable():
    offenders = [
        path.name for path in sorted((REPO / "test").rglob("*.py"))
        if path.name not in ALLOWED and path.name != __file__.rsplit("/", 1)[-1]
        and "sys.executable).parent" in path.read_text()
    ]
    assert not offenders, offenders
