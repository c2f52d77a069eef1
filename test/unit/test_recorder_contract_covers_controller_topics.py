"""Every topic the package's nodes publish (docs/interfaces.md) is in the recorder's contract with
the documented type, so that a recorder started first subscribes it before its publisher exists
and misses none of its first messages (a topic found later in the graph loses what came before,
e.g. the first second of /idic/orientation_error of a Panda run on a loaded machine)."""

import re

from conftest import REPO

from ddarm_idic.contract.topics import BY_NAME

ROW = re.compile(r"^\| `(/[^`]+)`(?:, `(/[^`]+)`)? \| (\w+)/(\w+)\b[^|]*\| (\w+) \|")


def documented_topics():
    """(topic, 'pkg/msg/Type', publisher) of each topic row of docs/interfaces.md."""
    rows = []
    for line in (REPO / "docs" / "interfaces.md").read_text().splitlines():
        match = ROW.match(line)
        if match:
            first, second, pkg, name, publisher = match.groups()
            for topic in (first, second):
                if topic:
                    rows.append((topic, f"{pkg}/msg/{name}", publisher))
    return rows


def test_interfaces_table_is_parsed():
    topics = {t for t, _, _ in documented_topics()}
    assert {"/joint_states", "/idic/task_error", "/idic/orientation_error", "/idic/command"} <= topics


def test_every_topic_of_the_package_nodes_is_in_the_contract():
    package_nodes = {"simulator", "idic_controller", "trajectory"}
    missing, wrong = [], []
    for topic, msgtype, publisher in documented_topics():
        if publisher not in package_nodes or topic.startswith("/simulator/driver_rate"):
            continue  # the control-rate copies go to the controller only (the bag has /joint_states)
        if topic not in BY_NAME:
            missing.append(topic)
        elif BY_NAME[topic].type != msgtype:
            wrong.append((topic, BY_NAME[topic].type, msgtype))
    assert not missing and not wrong, (missing, wrong)
