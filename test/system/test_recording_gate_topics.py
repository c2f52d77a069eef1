"""The 25 kHz topics the simulator waits on for the recorder: those the params file's recorder records."""

from conftest import CONFIG

from ddarm_idic.contract.recorder import DEFAULT_TOPICS
from ddarm_idic.cli.recording_gate import STATE_TOPICS, recorded_state_topics, recorder_topics


def write(tmp_path, text):
    path = tmp_path / "p.yaml"
    path.write_text(text)
    return path


def test_the_packages_config_records_both(tmp_path):
    assert set(STATE_TOPICS) <= set(DEFAULT_TOPICS)
    assert recorded_state_topics(CONFIG) == ["/joint_states", "/ft_sensor/wrench"]
    # no recorder section, no topics: the recorder's defaults, which have both
    assert recorded_state_topics(write(tmp_path, "simulator:\n  ros__parameters:\n    duration: 1.0\n")) == list(STATE_TOPICS)


def test_only_the_recorded_ones(tmp_path):
    path = write(tmp_path, "recorder:\n  ros__parameters:\n    topics: [/ft_sensor/wrench, /clock]\n")
    assert recorded_state_topics(path) == ["/ft_sensor/wrench"]
    path = write(tmp_path, "/recorder:\n  ros__parameters:\n    topics: [/idic/contact_force]\n")
    assert recorded_state_topics(path) == []


def test_the_nodes_own_section_wins_over_the_wildcard(tmp_path):
    path = write(tmp_path, "recorder:\n  ros__parameters:\n    topics: [/joint_states]\n"
                           "/**:\n  ros__parameters:\n    topics: [/clock]\n")
    assert recorder_topics(path) == ["/joint_states"]
    path = write(tmp_path, "/**:\n  ros__parameters:\n    topics: [/clock]\n")
    assert recorded_state_topics(path) == []


def test_an_unreadable_file_leaves_the_defaults(tmp_path):
    assert recorder_topics(tmp_path / "missing.yaml") is None
    assert recorder_topics(write(tmp_path, "[: not yaml")) is None
