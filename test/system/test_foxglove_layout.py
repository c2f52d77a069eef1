"""docs/foxglove_layout.json opens the demo bag on the Fig. 3 quantities: every plotted message
path names a topic the recorder writes and a field its message type has (indices within the
arm's 3 joints / r = 1 null coordinate), header stamps are used only where there is a header,
and the panel tree holds exactly the configured panels."""

import importlib
import json
import re
from pathlib import Path

from ddarm_idic.contract.recorder import DEFAULT_TOPICS
from ddarm_idic.contract.topics import BY_NAME

LAYOUT = Path(__file__).resolve().parents[2] / "docs" / "foxglove_layout.json"
FIG3_TOPICS = {"/joint_states", "/idic/task_error", "/idic/null_velocity", "/idic/null_velocity_reference",
               "/idic/manipulability", "/effort_controller/commands", "/ft_sensor/wrench"}
ARRAY_LENGTHS = {"/joint_states": 3, "/effort_controller/commands": 3, "/idic/null_velocity": 1,
                 "/idic/null_velocity_reference": 1}
PATH = re.compile(r"^(/[\w/]+)\.([\w.\[\]]+)$")


def message_class(type_name):
    package, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


def resolve(msg_class, fields):
    """The ROS type string of the field chain ``fields`` (e.g. ['wrench', 'force', 'x'])."""
    cls, kind = msg_class, None
    for i, field in enumerate(fields):
        name, _, index = field.partition("[")
        types = cls.get_fields_and_field_types()
        assert name in types, f"{cls.__name__} has no field '{name}' (has {sorted(types)})"
        kind = types[name]
        if index:
            assert kind.startswith("sequence<") or kind.endswith("]"), f"{name} is not an array ({kind})"
            kind = kind.removeprefix("sequence<").removesuffix(">")
        if i + 1 < len(fields):
            package, _, type_name = kind.partition("/")
            cls = getattr(importlib.import_module(f"{package}.msg"), type_name)
    return kind


def plot_paths(layout):
    for panel_id, config in layout["configById"].items():
        assert panel_id.startswith("Plot!"), panel_id
        for path in config["paths"]:
            yield panel_id, path


def panel_ids(tree):
    if isinstance(tree, str):
        return [tree]
    assert tree["direction"] in ("row", "column")
    return panel_ids(tree["first"]) + panel_ids(tree["second"])


def test_layout_plots_fig3_from_the_demo_bags_topics():
    layout = json.loads(LAYOUT.read_text())
    assert sorted(panel_ids(layout["layout"])) == sorted(layout["configById"])
    assert len(layout["configById"]) == 6  # Fig. 3 (a)-(f)
    topics = set()
    for panel_id, path in plot_paths(layout):
        match = PATH.match(path["value"])
        assert match, path["value"]
        topic, fields = match.group(1), match.group(2).split(".")
        assert topic in DEFAULT_TOPICS, f"{topic} is not recorded by default"
        topics.add(topic)
        msg_class = message_class(BY_NAME[topic].type)
        kind = resolve(msg_class, fields)
        assert kind in ("double", "float"), (path["value"], kind)  # a number to plot
        for index in re.findall(r"\[(\d+)\]", path["value"]):
            assert int(index) < ARRAY_LENGTHS[topic], path["value"]
        has_header = "header" in msg_class.get_fields_and_field_types()
        assert path["timestampMethod"] == ("headerStamp" if has_header else "receiveTime"), path
        assert path["enabled"] is True
    assert FIG3_TOPICS <= topics, FIG3_TOPICS - topics
