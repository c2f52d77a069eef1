"""Shared fixtures for tests that start ROS 2 nodes as subprocesses.

Every test that starts nodes gets its own ROS_DOMAIN_ID (``ros_env``), so that
runs never see each other's topics, and discovery stays on this host.
"""

from __future__ import annotations

import ast
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ddarm_idic.ros.domain_locks import DOMAIN_IDS, MAKE_DEMO_DOMAIN_ID, acquire_domain_id  # noqa: F401
from ddarm_idic.contract.recorder import DEFAULT_TOPICS

#: the recorder's start line with its default topic list (config/ddarm_idic.yaml has the same)
RECORDING_DEFAULTS = f"recording {len(DEFAULT_TOPICS)} topics"

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / "config" / "ddarm_idic.yaml"
BIN = Path(sys.executable).parent

# Each test's ROS_DOMAIN_ID: an exclusive lock on it for the test's whole duration, shared with
# every pytest process and benchmark on this machine (ddarm_idic/ros/domain_locks.py).


@pytest.fixture
def ros_env():
    """Environment for node subprocesses: a ROS_DOMAIN_ID of its own, localhost-only discovery."""
    domain, lock = acquire_domain_id()
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(domain)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONUNBUFFERED"] = "1"
    env.setdefault("RCUTILS_COLORIZED_OUTPUT", "0")
    try:
        yield env
    finally:
        lock.close()  # releases the flock


def executable_dirs() -> list:
    """Where this package's console scripts may be, in the order they are looked for.

    1. ``$DDARM_IDIC_EXECUTABLES`` (a directory), when set;
    2. ``<prefix>/lib/ddarm_idic`` of the ament index (AMENT_PREFIX_PATH): where colcon
       installs them, what ``colcon test`` and a sourced workspace see (bringup looks there
       too);
    3. the running Python's bin directory (``.venv/bin`` for ``make test``);
    4. every directory on PATH.
    """
    dirs = []
    if os.environ.get("DDARM_IDIC_EXECUTABLES"):
        dirs.append(Path(os.environ["DDARM_IDIC_EXECUTABLES"]))
    try:
        from ament_index_python.packages import get_package_prefix

        dirs.append(Path(get_package_prefix("ddarm_idic")) / "lib" / "ddarm_idic")
    except (ImportError, LookupError, OSError):  # no ament index, AMENT_PREFIX_PATH unset, not in it
        pass
    dirs.append(BIN)
    dirs += [Path(p) for p in os.environ.get("PATH", "").split(os.pathsep) if p]
    return dirs


def _is_package_script(path: Path) -> bool:
    """A console script of this package (pip and setuptools both name the distribution)."""
    try:
        head = path.read_bytes()[:4096]
    except OSError:
        return False
    return os.access(path, os.X_OK) and (b"ddarm_idic" in head or b"ddarm-idic" in head)


def executable(name: str) -> str:
    """Path of this package's console script ``name`` (see :func:`executable_dirs`)."""
    dirs = executable_dirs()
    for folder in dirs:
        path = folder / name
        if path.is_file() and _is_package_script(path):
            return str(path)
    raise FileNotFoundError(
        f"console script '{name}' of ddarm_idic not found in {[str(d) for d in dirs[:3]]} or on PATH "
        "(make setup, or colcon build and source install/setup.bash)"
    )


#: how long a node may take to exit after SIGINT before it is killed (bringup waits as long)
STOP_TIMEOUT_S = 60.0


class NodeProcesses:
    """Starts node executables and makes sure none outlives the test."""

    def __init__(self, env, tmp_path):
        self.env = env
        self.tmp_path = tmp_path
        self.procs = []

    def start(self, name, *ros_args, params_file=CONFIG, args=(), log_name=None, cwd=None):
        cmd = [executable(name), *args, "--ros-args"]
        if params_file is not None:
            cmd += ["--params-file", str(params_file)]
        cmd += list(ros_args)
        log_path = self.tmp_path / f"{log_name or name}.log"
        log = open(log_path, "w")
        proc = subprocess.Popen(
            cmd, env=self.env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True, cwd=cwd
        )
        proc.log_path = log_path
        self.procs.append(proc)
        return proc

    @staticmethod
    def log_text(proc) -> str:
        return Path(proc.log_path).read_text(errors="replace")

    def stop(self, proc, sig=signal.SIGINT, timeout=None):
        """Signal ``proc``'s group and wait for it: SIGKILL (a non-zero return code, a red
        ``nodes.stop(p) == 0``) only after ``STOP_TIMEOUT_S``, a failure bound, not a speed
        check: under load nodes were seen taking more than 3 s to exit."""
        timeout = STOP_TIMEOUT_S if timeout is None else timeout
        if proc.poll() is None:
            try:
                os.killpg(proc.pid, sig)
            except ProcessLookupError:
                pass
            try:
                proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
        return proc.returncode

    def stop_all(self):
        for proc in reversed(self.procs):
            self.stop(proc)


@pytest.fixture
def nodes(ros_env, tmp_path):
    """Start node subprocesses on the test's own domain; all are stopped afterwards."""
    procs = NodeProcesses(ros_env, tmp_path)
    yield procs
    procs.stop_all()


def wait_until(predicate, timeout, interval=0.05):
    """Poll ``predicate`` until it returns truthy or ``timeout`` seconds pass."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(interval)
    return predicate()


@pytest.fixture
def context():
    """An rclpy context of the test's own, without rclpy's signal handlers, for nodes built
    in-process (parameter declaration and validation tests)."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    ctx = rclpy.Context()
    rclpy.init(args=[], context=ctx, signal_handler_options=SignalHandlerOptions.NO)
    yield ctx
    ctx.try_shutdown()


def pytest_terminal_summary(terminalreporter):
    """Every skipped check, with its reason, under a heading of its own at the end of the run:
    a check this machine cannot make (a tmpfs mount refused to a non-root user, no git checkout)
    is reported as not made, not folded into a count."""
    skipped = terminalreporter.stats.get("skipped", [])
    if not skipped:
        return
    terminalreporter.section(f"{len(skipped)} check(s) NOT made on this machine", sep="!")
    for report in skipped:
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        terminalreporter.write_line(f"{report.nodeid}: {reason}")


def console_scripts() -> list:
    """Names of the console scripts declared in setup.py (read with ast, not by running it)."""
    tree = ast.parse((REPO / "setup.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            for key, value in zip(node.keys, node.values):
                if isinstance(key, ast.Constant) and key.value == "console_scripts":
                    return [ast.literal_eval(item).split("=")[0].strip() for item in value.elts]
    raise AssertionError("setup.py declares no console_scripts")
