"""The Fast DDS discovery profile of the simulated setup: when it applies, and that Fast DDS takes it.

bringup (and the launch file) set FASTRTPS_DEFAULT_PROFILES_FILE to config/fastdds_discovery.xml
for every node unless the RMW is not Fast DDS, the user set a profile of their own, or
DDARM_IDIC_DISCOVERY_PROFILE=0.  The file must be one Fast DDS parses: a participant created
with it prints no XML error, while a broken copy does (so the check can fail).
"""

import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from ddarm_idic.cli import bringup
from ddarm_idic.ros.discovery_profile import PROFILE_VARIABLE, discovery_profile, profile_path

REPO = Path(__file__).resolve().parents[2]
NS = {"f": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}


def test_the_profile_is_the_packages_config_file():
    assert profile_path() == REPO / "config" / "fastdds_discovery.xml"
    assert discovery_profile({}) == str(profile_path())
    assert discovery_profile({"RMW_IMPLEMENTATION": "rmw_fastrtps_cpp"}) == str(profile_path())
    assert discovery_profile({"RMW_IMPLEMENTATION": "rmw_fastrtps_dynamic_cpp"}) == str(profile_path())
    assert discovery_profile({}, "/opt/ws/share/ddarm_idic/config/fastdds_discovery.xml").startswith("/opt/ws")


@pytest.mark.parametrize("env", [
    {"RMW_IMPLEMENTATION": "rmw_cyclonedds_cpp"},
    {"RMW_IMPLEMENTATION": "rmw_zenoh_cpp"},
    {"FASTRTPS_DEFAULT_PROFILES_FILE": "/home/me/mine.xml"},
    {"FASTDDS_DEFAULT_PROFILES_FILE": "/home/me/mine.xml"},
    {"DDARM_IDIC_DISCOVERY_PROFILE": "0"},
    {"DDARM_IDIC_DISCOVERY_PROFILE": "off"},
])
def test_it_does_not_apply(env):
    assert discovery_profile(env) is None


def test_bringup_sets_it_for_itself_and_its_nodes_and_keeps_the_users_choice():
    env = {}
    assert bringup.configure_discovery(env) == str(profile_path())
    assert env == {PROFILE_VARIABLE: str(profile_path()), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    env = {"FASTDDS_DEFAULT_PROFILES_FILE": "/home/me/mine.xml", "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}
    assert bringup.configure_discovery(env) is None
    assert env == {"FASTDDS_DEFAULT_PROFILES_FILE": "/home/me/mine.xml", "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}


def test_it_changes_only_the_participant_announcements():
    root = ET.parse(profile_path()).getroot()
    participants = root.findall("f:participant", NS)
    assert len(participants) == 1 and participants[0].get("is_default_profile") == "true"
    assert len(list(root)) == 1  # no writer, reader or transport profile
    discovery = participants[0].find("f:rtps/f:builtin/f:discovery_config", NS)
    assert sorted(child.tag.split("}")[1] for child in discovery) == ["initialAnnouncements", "leaseAnnouncement"]

    def seconds(element):
        return int(element.find("f:sec", NS).text) + int(element.find("f:nanosec", NS).text) * 1e-9

    # faster than Fast DDS's defaults (one announcement every 3 s, 5 initial ones 0.1 s apart)
    assert seconds(discovery.find("f:leaseAnnouncement", NS)) == 0.5
    initial = discovery.find("f:initialAnnouncements", NS)
    assert int(initial.find("f:count", NS).text) == 10 and seconds(initial.find("f:period", NS)) == 0.1


PARTICIPANT = ("import rclpy; rclpy.init(); node = rclpy.create_node('profile_check'); "
               "print('node', node.get_name()); node.destroy_node(); rclpy.shutdown()")


ANSI = re.compile(r"\x1b\[[0-9;]*m")


def participant_output(ros_env, profile):
    env = dict(ros_env, **{PROFILE_VARIABLE: str(profile)})
    env.pop("FASTDDS_DEFAULT_PROFILES_FILE", None)
    done = subprocess.run([sys.executable, "-c", PARTICIPANT], env=env, capture_output=True, text=True, timeout=60)
    return done.returncode, done.stdout + done.stderr


def xml_parser_errors(output: str) -> list:
    """Fast DDS's XML parser errors in a process's output (colour codes removed); other Fast DDS
    errors (an SHM transport line under load) are not the parser's."""
    plain = ANSI.sub("", output)
    return [line for line in plain.splitlines() if "[XMLPARSER Error]" in line]


def test_fast_dds_parses_it(ros_env, tmp_path):
    code, output = participant_output(ros_env, profile_path())
    assert code == 0 and "node profile_check" in output, output
    assert not xml_parser_errors(output), output
    broken = tmp_path / "broken.xml"
    broken.write_text(profile_path().read_text().replace("<count>10</count>", "<count>ten</count>"))
    code, output = participant_output(ros_env, broken)
    errors = xml_parser_errors(output)
    assert any("<count>" in line for line in errors), output
    assert any(f"Error parsing '{broken}'" in line for line in errors), output
