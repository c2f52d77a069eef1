"""`make demo` runs on a ROS domain of its own (never one the tests lock) and bringup keeps DDS
discovery on this host, unless the user set ROS_DOMAIN_ID / ROS_AUTOMATIC_DISCOVERY_RANGE."""

import os
import shutil
import subprocess

import pytest
from conftest import DOMAIN_IDS, MAKE_DEMO_DOMAIN_ID, REPO

from ddarm_idic.cli import bringup


def demo_command(env):
    """The bringup line `make -n demo` prints (nothing is run)."""
    proc = subprocess.run(["make", "-n", "-C", str(REPO), "demo"], env=env, capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    return next(line for line in proc.stdout.splitlines() if "bin/bringup" in line)


@pytest.mark.skipif(shutil.which("make") is None, reason="make is not installed")
def test_make_demo_uses_its_own_domain_or_the_users():
    env = {k: v for k, v in os.environ.items() if k not in ("ROS_DOMAIN_ID", "MAKEFLAGS", "MFLAGS")}
    line = demo_command(env)
    assert line.startswith(f"ROS_DOMAIN_ID={MAKE_DEMO_DOMAIN_ID} ")
    assert MAKE_DEMO_DOMAIN_ID != 0 and MAKE_DEMO_DOMAIN_ID not in DOMAIN_IDS
    assert demo_command({**env, "ROS_DOMAIN_ID": "23"}).startswith("ROS_DOMAIN_ID=23 ")


@pytest.mark.parametrize("user, expected", [(None, "LOCALHOST"), ("", "LOCALHOST"), ("SUBNET", "SUBNET"),
                                            ("OFF", "OFF")])
def test_bringup_keeps_discovery_on_the_host_unless_told(monkeypatch, tmp_path, user, expected):
    if user is None:
        monkeypatch.delenv("ROS_AUTOMATIC_DISCOVERY_RANGE", raising=False)
    else:
        monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", user)
    # a missing params file: bringup stops before starting anything, the environment already set
    assert bringup.main(["--params-file", str(tmp_path / "missing.yaml")]) == 2
    # children inherit os.environ (Bringup copies it), and so does bringup's own node
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == expected
    assert bringup.Bringup(bringup.build_parser().parse_args([])).env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == expected
