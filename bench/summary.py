"""bench/results/summary.md (+ summary.json) from the whole-system benchmark, and the short
table between the ``bench`` markers of the README (``make bench`` rewrites it).

Figures: real-time factor with and without recording, CPU per process in core-seconds per
sim-second (from the first control tick to the simulator's end, start-up excluded), start to
first control tick; medians with min-max over the repetitions, the load average around the runs.
"""

from __future__ import annotations

import json
from pathlib import Path

from bench.common import RESULTS, machine

README = Path(__file__).resolve().parents[1] / "README.md"
BEGIN = "<!-- bench:begin (make bench writes this table) -->"
END = "<!-- bench:end -->"
PROCESS_ORDER = ("simulator", "idic_controller", "recorder", "trajectory", "bringup")


def _cell(stat, fmt="{:.2f}") -> str:
    if not stat:
        return "–"
    med, lo, hi = stat["median"], stat["min"], stat["max"]
    if med != med:  # NaN: not measured
        return "–"
    return f"{fmt.format(med)} ({fmt.format(lo)}–{fmt.format(hi)})"


def rows(system: dict) -> list:
    """(figure, target, with recording, without recording) rows."""
    rec, norec = system.get("recording") or {}, system.get("no_recording") or {}
    targets = system["targets"]
    out = [("real-time factor",
            f"≥ {targets['real_time_factor_recording']} / "
            f"≥ {targets['real_time_factor_no_recording']}",
            _cell(rec.get("real_time_factor")), _cell(norec.get("real_time_factor")))]
    for name in PROCESS_ORDER:
        target = targets["core_s_per_sim_s"].get(name)
        out.append((f"{name}, core-s per sim-s", f"≤ {target}" if target is not None else "",
                    _cell(rec.get("core_s_per_sim_s", {}).get(name), "{:.3f}"),
                    _cell(norec.get("core_s_per_sim_s", {}).get(name), "{:.3f}")))
    out.append(("start to first control tick (s)", f"≤ {targets['start_to_first_control_tick_s']}",
                _cell(rec.get("start_to_first_control_tick_s"), "{:.1f}"),
                _cell(norec.get("start_to_first_control_tick_s"), "{:.1f}")))
    out.append(("load average (1 min) during the runs", "",
                _cell(rec.get("load_average_1min"), "{:.1f}"),
                _cell(norec.get("load_average_1min"), "{:.1f}")))
    return out


def issue_22_rows(system: dict) -> list:
    """(figure, target, in-process, over DDS, without recording) rows of issue 22's table, from
    a payload with the three lockstep variants and the realtime runs (bench_system)."""
    rec, dds = system.get("recording") or {}, system.get("recording_over_dds") or {}
    norec, rt = system.get("no_recording") or {}, system.get("realtime_recording") or {}
    rt_norec = system.get("realtime_no_recording") or {}
    targets = system.get("issue_22_targets") or {}

    def core(agg, name=None):
        if name is None:
            return _cell(agg.get("core_s_per_sim_s_all_processes"))
        return _cell((agg.get("core_s_per_sim_s") or {}).get(name))

    def realtime(agg):
        if not agg:
            return "–"
        return f"{_cell(agg.get('real_time_factor'), '{:.3f}')}; {agg.get('late_periods')}"

    ratio = (system.get("ratios") or {}).get("real_time_factor_in_process_over_dds")
    return [
        ("RTF, lockstep, every message recorded", f"≥ {targets.get('real_time_factor_recording')}",
         _cell(rec.get("real_time_factor")), _cell(dds.get("real_time_factor")), ""),
        ("RTF without recording", f"≥ {targets.get('real_time_factor_no_recording')}", "", "",
         _cell(norec.get("real_time_factor"))),
        ("simulator core-s per sim-s", f"≤ {targets.get('simulator_core_s_per_sim_s_recording')}",
         core(rec, "simulator"), core(dds, "simulator"), core(norec, "simulator")),
        ("all processes together, core-s per sim-s",
         f"≤ {targets.get('all_processes_core_s_per_sim_s_recording')}",
         core(rec), core(dds), core(norec)),
        ("start to first tick (s)", f"≤ {targets.get('start_to_first_control_tick_s')}",
         _cell(rec.get("start_to_first_control_tick_s")),
         _cell(dds.get("start_to_first_control_tick_s")),
         _cell(norec.get("start_to_first_control_tick_s"))),
        ("`mode: realtime` with controller and recorder: RTF; late periods",
         f"≥ {targets.get('realtime_real_time_factor')}; none",
         realtime(rt), "", realtime(rt_norec)),
        ("RTF in-process / over DDS, per repetition", "", _cell(ratio), "", ""),
        ("load average (1 min) during the runs", "", _cell(rec.get("load_average_1min"), "{:.1f}"),
         _cell(dds.get("load_average_1min"), "{:.1f}"),
         _cell(norec.get("load_average_1min"), "{:.1f}")),
    ]


def issue_22_table(system: dict) -> str:
    lines = ["| figure | target | `--record` (in-process) | `--record --record-over-dds` | "
             "without |", "|---|---|---|---|---|"]
    lines += [f"| {' | '.join(row)} |" for row in issue_22_rows(system)]
    return "\n".join(lines)


def table(system: dict) -> str:
    lines = ["| figure | target | with recording | without recording |", "|---|---|---|---|"]
    lines += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in rows(system)]
    return "\n".join(lines)


def short_table(system: dict) -> str:
    """The README's table: real-time factors, the simulator's and the controller's CPU, start-up."""
    keep = ("real-time factor", "simulator, core-s per sim-s", "idic_controller, core-s per sim-s",
            "recorder, core-s per sim-s", "start to first control tick (s)",
            "load average (1 min) during the runs")
    lines = ["| `bringup --mode lockstep`, paper scenario | target | with `--record` | without |",
             "|---|---|---|---|"]
    lines += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in rows(system) if a in keep]
    return "\n".join(lines)


def markdown(system: dict) -> str:
    reps = max((system.get(k) or {}).get("repetitions", 0) for k in ("recording", "no_recording"))
    m = system.get("machine") or machine()
    figures = []
    for key in ("recording", "no_recording"):
        agg = system.get(key) or {}
        if agg:
            figures.append(
                f"{key.replace('_', ' ')}: max free-motion error "
                f"{max(v for v in agg['max_free_motion_error_m'] if v is not None) * 1e3:.4f} mm, "
                f"peak force {agg['peak_contact_force_N'][0]:.2f} N, midpoint "
                f"{agg['contact_force_at_path_midpoint_N'][0]:.2f} N")
    text = [
        "# `make bench`: whole system",
        "",
        f"`bringup --mode lockstep --duration {system['sim_duration_s']}` (the paper scenario), "
        f"{reps} repetitions each, with and without `--record`, interleaved. Medians (min–max). "
        "CPU per process from /proc, from the first control tick to the simulator's end (start-up "
        "excluded), divided by the sim time. The RTF depends on the machine's load (last row); the "
        "core-seconds per sim-second much less.",
        "",
        table(system),
        "",
        *(["## Recorded runs at real time (issue 22)", "",
           "The lockstep runs in three variants, interleaved; the realtime runs recorded "
           "in-process (`bringup --mode realtime --record`). Medians (min–max).", "",
           issue_22_table(system), ""] if system.get("recording_over_dds") else []),
        f"Machine: {m.get('cores')} cores, {m.get('cpu_model')}, Python {m.get('python')}, "
        f"{m.get('date')}.",
        "",
        "Scenario figures (must stay 0.0132 mm, 135.13 N, 51.63 N): " + "; ".join(figures) + ".",
    ]
    rec = system.get("recording") or {}
    if rec.get("messages_recorded"):
        text.append(f"Messages recorded per run: {rec['messages_recorded']['median']:.0f} "
                    f"(/joint_states: {rec['joint_states_recorded']}).")
    return "\n".join(text) + "\n"


def update_readme(system: dict, readme: Path = README) -> bool:
    """Replace the table between BEGIN and END in ``readme``; False if the markers are missing."""
    text = readme.read_text()
    start, end = text.find(BEGIN), text.find(END)
    if start < 0 or end < start:
        return False
    new = text[: start + len(BEGIN)] + "\n" + short_table(system) + "\n" + text[end:]
    readme.write_text(new)
    return True


def write(system: dict, results: Path = RESULTS, readme: Path | None = README) -> Path:
    results.mkdir(parents=True, exist_ok=True)
    summary = {"rows": rows(system), "recording": system.get("recording"),
               "no_recording": system.get("no_recording"), "targets": system["targets"],
               "machine": system.get("machine")}
    (results / "summary.json").write_text(json.dumps(summary, indent=2))
    path = results / "summary.md"
    path.write_text(markdown(system))
    if readme is not None:
        update_readme(system, readme)
    return path


if __name__ == "__main__":  # rewrite summary.md and the README from the last system.json
    payload = json.loads((RESULTS / "system.json").read_text())
    print(write(payload))
