"""`bringup --record PATH` records from within the simulator's process (its ``record``
parameter, with the recorder's topics and storage of the parameter file), starts no recorder
process and stops the simulator last, with the recorder's time to close the bag;
``--record-over-dds`` keeps the recorder process (no DDS)."""

import argparse
from pathlib import Path

import yaml
from conftest import CONFIG

from ddarm_idic.cli import bringup


def args(**kw):
    base = dict(params_file=CONFIG, mode="lockstep", duration=None, record=None, out=None,
                record_over_dds=False, sigint_timeout=3.0, sigterm_timeout=1.5,
                match_timeout=30.0)
    base.update(kw)
    return argparse.Namespace(**base)


class Named:
    def __init__(self, name):
        self.name = name


def test_record_is_in_process_by_default():
    parsed = bringup.build_parser().parse_args(["--record", "/tmp/bag"])
    assert parsed.record == "/tmp/bag" and parsed.record_over_dds is False
    assert bringup.build_parser().parse_args(["--record", "/b", "--record-over-dds"]).record_over_dds


def test_the_simulator_gets_the_bag_and_no_recorder_process_starts(tmp_path):
    plan = dict(bringup.Bringup(args(record="/tmp/bag", duration=1.0)).commands(Path("/b")))
    assert list(plan) == ["trajectory", "simulator", "idic_controller"]
    # no wait for a recorder over DDS (the simulator waits for its own recorder); the
    # recorder's section of the file gives the topics and the storage
    recorder = yaml.safe_load(CONFIG.read_text())["recorder"]["ros__parameters"]
    assert plan["simulator"][4:] == ["-p", "mode:=lockstep", "-p", "record:=/tmp/bag",
                                     "-p", f"record_topics:=[{','.join(recorder['topics'])}]",
                                     "-p", f"record_storage:={recorder['storage']}",
                                     "-p", "driver_rate_copies:=false", "-p", "duration:=1.0"]
    assert "/joint_states" in recorder["topics"] and recorder["storage"] == "mcap"
    # the recorder's topics and storage of the parameter file: the same bag either way
    params = tmp_path / "p.yaml"
    params.write_text("recorder:\n  ros__parameters:\n    topics: [/joint_states, /clock]\n"
                      "    storage: sqlite3\n")
    plan = dict(bringup.Bringup(args(record="/tmp/bag", params_file=params, mode="realtime"))
                .commands(Path("/b")))
    assert plan["simulator"][4:] == ["-p", "mode:=realtime", "-p", "record:=/tmp/bag",
                                     "-p", "record_topics:=[/joint_states,/clock]",
                                     "-p", "record_storage:=sqlite3", "-p", "wait_for_peers:=true"]


def test_the_process_writing_the_bag_is_stopped_last():
    in_process = bringup.Bringup(args(record="/tmp/bag"))
    assert in_process.records(Named("simulator")) and not in_process.records(Named("trajectory"))
    over_dds = bringup.Bringup(args(record="/tmp/bag", record_over_dds=True))
    assert over_dds.records(Named("recorder")) and not over_dds.records(Named("simulator"))
    assert not bringup.Bringup(args()).records(Named("simulator"))
