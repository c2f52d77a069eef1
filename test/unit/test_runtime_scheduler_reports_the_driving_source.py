"""runtime.scheduler with streamed targets: each switch of the driving source is published in the
status (``source``) and logged at the tick it happens, once (a stream of targets is one switch);
new target limits and twist_timeout are checked by their specs and applied at the next tick."""

import numpy as np

from ddarm_idic.contract.controller import controller_parameters
from ddarm_idic.runtime.target_stream import StreamLimits
from reference_source_cases import circle_reference
from scheduler_port import JOINTS, PERIOD_NS, Q0, make

ZERO = np.zeros(3)


def sources(port):
    """The source of each status published, repeats (other fields changed) left out."""
    out = []
    for _, _, values in port.statuses:
        if not out or out[-1] != values["source"]:
            out.append(values["source"])
    return out


def test_each_switch_is_in_the_status_and_the_log():
    scheduler, port, logger, _ = make("lockstep")
    rt = scheduler.rt
    scheduler.on_state(port.state(0, Q0, ZERO))
    assert rt.source.offer_pose("base_link", (0.3, 0.05, 0.0), (0, 0, 0, 1)) is None
    assert sources(port)[-1] == "reference"  # taken, not applied yet
    scheduler.on_state(port.state(PERIOD_NS, Q0, ZERO))
    assert sources(port)[-1] == "target_pose"
    assert port.statuses[-1][1] == "controlling: following ~/target_pose"
    for k in range(2, 10):  # a stream of targets: no more switches
        rt.source.offer_pose("base_link", (0.3, 0.05 + 0.001 * k, 0.0), (0, 0, 0, 1))
        scheduler.on_state(port.state(k * PERIOD_NS, Q0, ZERO))
    rt.source.offer_twist("base_link", (0.0, 0.05, 0.0), ZERO)
    scheduler.on_state(port.state(10 * PERIOD_NS, Q0, ZERO))
    scheduler.on_reference(circle_reference(), 0)
    scheduler.on_state(port.state(11 * PERIOD_NS, Q0, ZERO))
    assert sources(port) == ["reference", "target_pose", "target_twist", "reference"]
    lines = [text for _, text in logger.lines if text.startswith("source: ")]
    assert len(lines) == 3, lines
    assert lines[0].startswith("source: target_pose drives from 0.004000 s")
    assert lines[2].startswith("source: reference drives from 0.044000 s")
    assert "joined from the reference state" in logger.text()


def test_target_limits_are_checked_and_applied_at_the_next_tick():
    scheduler, port, logger, _ = make("lockstep")
    rt = scheduler.rt
    assert rt.stream.limits == StreamLimits() and rt.stream.twist_timeout == 0.1
    specs = {s.name: s for s in controller_parameters(rt.arm, JOINTS, [200.0] * 3, lambda v: 0)}
    for name in ("target_max_velocity", "target_max_acceleration", "target_max_jerk"):
        check = specs[name].check
        assert check([0.5, 2.0]) is None
        for bad in ([0.5], [0.5, 2.0, 1.0], [0.0, 1.0], [float("nan"), 1.0], [1.0, -2.0], [1e9, 1]):
            assert check(bad), (name, bad)
    assert specs["twist_timeout"].check(0.25) is None
    for bad in (0.0, -1.0, float("inf"), 100.0):
        assert specs["twist_timeout"].check(bad), bad
    scheduler.on_state(port.state(0, Q0, ZERO))
    rt.staging.stage({"target_max_velocity": [0.5, 2.0], "target_max_jerk": [20.0, 50.0],
                      "twist_timeout": 0.25})
    assert rt.stream.limits == StreamLimits()  # not before the tick
    scheduler.on_state(port.state(PERIOD_NS, Q0, ZERO))
    assert rt.stream.limits == StreamLimits(velocity=(0.5, 2.0), acceleration=(1.0, 4.0),
                                            jerk=(20.0, 50.0))
    assert rt.stream.twist_timeout == 0.25
