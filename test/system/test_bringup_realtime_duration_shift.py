"""bringup --mode realtime keeps --duration relative to the path: the simulator's end moves by the
path's late start (start time - start_delay of the params file) (no DDS)."""

import argparse

from conftest import CONFIG

from ddarm_idic.cli import bringup


def args(tmp_params=CONFIG, **kw):
    base = dict(params_file=tmp_params, mode="realtime", duration=3.0, record=None, out=None,
                sigint_timeout=3.0, sigterm_timeout=1.5, match_timeout=30.0)
    base.update(kw)
    return argparse.Namespace(**base)


class FakeNode:
    def __init__(self):
        self.clients = []

    def create_client(self, srv_type, name):
        self.clients.append(name)
        return object()


def test_start_delay_is_read_from_the_params_file(tmp_path):
    assert bringup.Bringup(args()).start_delay() == 0.5  # config/ddarm_idic.yaml
    other = tmp_path / "p.yaml"
    other.write_text("trajectory:\n  ros__parameters:\n    start_delay: 1.25\n")
    assert bringup.Bringup(args(tmp_params=other)).start_delay() == 1.25


def test_late_path_moves_the_simulator_duration():
    b = bringup.Bringup(args())
    b.node = FakeNode()
    b._shift_realtime_duration(2.0)  # path stamped 1.5 s after start_delay
    ((client, request, future, what),) = b._requests  # the pending parameter sets
    assert b.node.clients == ["/simulator/set_parameters"] and future is None
    (param,) = request.parameters
    assert param.name == "duration" and abs(param.value.double_value - 4.5) < 1e-12


def test_on_time_path_leaves_the_duration_alone():
    b = bringup.Bringup(args())
    b.node = FakeNode()
    b._shift_realtime_duration(0.5)
    assert b._requests == [] and b.node.clients == []
