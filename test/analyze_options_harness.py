"""``analyze`` with options on the core scenario bag (written once per session by
ddarm_idic.bag.core_bag, shared with test_analyze_paper_metrics.py), and the bag's wrenches read
straight from the file, for expectations that do not use the analysis code.

One analyze run serves the option tests (test_analyze_*_option.py), each checking its own
option: ``--urdf`` (a tool D further out: moves x, not the ee_link orientation or the wrenches),
``--contact-threshold`` (a function of |f| only) and ``--normal-axis`` do not interfere.
"""

from __future__ import annotations

import json
import subprocess

import numpy as np
from conftest import executable
from rosbags.highlevel import AnyReader

from ddarm_idic.core.model import default_urdf_path
from ddarm_idic.bag.core_bag import core_bags

RATE = "100"  # Hz of joint states analysed: a tenth of the default, enough for these checks
TOOL_EXTENSION = 0.05  # m: the --urdf copy's end-effector frame is this much further along link 3
CONTACT_THRESHOLD = 50.0  # N
NORMAL_AXIS = "y"
EE_JOINT = '<origin xyz="0.20 0 0" rpy="0 0 0"/>\n  </joint>\n  <link name="ee_link"/>'

_runs = {}


def core_bag(tmp_path_factory):
    return core_bags(tmp_path_factory.getbasetemp() / "shared")["mcap"]


def longer_tool_urdf(folder):
    """A copy of the package's URDF with ee_link TOOL_EXTENSION further out along link 3."""
    original = default_urdf_path().read_text()
    assert original.count(EE_JOINT) == 1
    urdf = folder / "longer_tool.urdf"
    urdf.write_text(original.replace(EE_JOINT, EE_JOINT.replace("0.20 0 0", f"{0.20 + TOOL_EXTENSION:.2f} 0 0")))
    return urdf


def analysed_with_options(tmp_path_factory) -> dict:
    """metrics.json of ``analyze BAG --rate 100 --urdf <longer tool> --contact-threshold 50
    --normal-axis y`` (run once per session)."""
    if "metrics" not in _runs:
        bag = core_bag(tmp_path_factory)
        folder = tmp_path_factory.mktemp("analyze_options")
        out = folder / "out"
        run = subprocess.run(
            [executable("analyze"), str(bag), "--out", str(out), "--rate", RATE, "--quiet",
             "--urdf", str(longer_tool_urdf(folder)), "--contact-threshold", str(CONTACT_THRESHOLD),
             "--normal-axis", NORMAL_AXIS],
            capture_output=True, text=True, timeout=600)
        assert run.returncode == 0, run.stderr
        _runs["metrics"] = json.loads((out / "metrics.json").read_text())
    return _runs["metrics"]


def bag_wrenches(bag):
    """(stamps ns, forces N x 3 in the wrench frame) of /ft_sensor/wrench (read once)."""
    if ("wrenches", str(bag)) in _runs:
        return _runs[("wrenches", str(bag))]
    stamps, forces = [], []
    with AnyReader([bag]) as reader:
        connections = [c for c in reader.connections if c.topic == "/ft_sensor/wrench"]
        for conn, _, raw in reader.messages(connections=connections):
            msg = reader.deserialize(raw, conn.msgtype)
            stamps.append(msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec)
            f = msg.wrench.force
            forces.append((f.x, f.y, f.z))
    _runs[("wrenches", str(bag))] = np.array(stamps, dtype=np.int64), np.array(forces)
    return _runs[("wrenches", str(bag))]
