"""runtime.scheduler, realtime: a 1 kHz state stream gives one tick per 4 ms control period (the
first state at or after each boundary), and each tick samples the reference at stamp + h with
h = the measured state-to-command latency + command_delay (the first tick: command_delay only)."""

from scheduler_port import PERIOD_NS, make

MS = 1_000_000
LATENCY = MS  # the node clock reads 1 ms after each state's stamp


def test_ticks_on_the_period_crossings_with_the_latency_horizon():
    scheduler, port, _, _ = make("realtime", command_delay=0.0005)
    for k in range(21):
        stamp = k * MS
        port.clock_ns = stamp + LATENCY
        scheduler.on_state(port.state(stamp))
    stamps = [stamp for stamp, _ in port.commands]
    assert stamps == [k * PERIOD_NS for k in range(6)]
    horizons = [result.reference_time_ns - stamp for stamp, result in port.outputs]
    assert horizons == [500_000] + [LATENCY + 500_000] * 5
    assert scheduler.rt.stats.states == 21
