"""`make bench`'s summary: medians and spread per figure from the whole-system runs, the README's
table replaced between its markers (idempotent), nothing else of the README touched."""

from bench import bench_system, summary


def run(record, rtf, sim_cpu, first):
    processes = ["simulator", "idic_controller", "trajectory", "bringup"] + (["recorder"] if record else [])
    r = {
        "recording": record, "wall_time_s": 10.0, "load_average_before": (1.0, 1.0, 1.0),
        "load_average_after": (3.0, 1.0, 1.0), "real_time_factor": rtf,
        "processes": {p: {"cpu_s": 2.0, "peak_memory_mb": 100.0} for p in processes},
        "core_s_per_sim_s": {p: (sim_cpu if p == "simulator" else 0.1) for p in processes},
        "first_command_s": first, "max_free_motion_error_m": 1.32e-5, "peak_contact_force_N": 135.13,
        "contact_force_at_path_midpoint_N": 51.63,
    }
    if record:
        r.update(messages_recorded=341000, joint_states_recorded=165034)
    return r


def payload():
    runs = [run(True, 0.5, 0.9, 2.0), run(True, 0.7, 1.1, 4.0), run(True, 0.6, 1.0, 3.0),
            run(False, 0.9, 0.5, 2.5), run(False, 1.1, 0.4, 2.0), run(False, 1.0, 0.6, 1.5)]
    return {"sim_duration_s": 6.6, "targets": bench_system.TARGETS,
            "recording": bench_system.aggregate([r for r in runs if r["recording"]]),
            "no_recording": bench_system.aggregate([r for r in runs if not r["recording"]])}


def test_table_has_medians_and_spread_per_figure():
    rows = {r[0]: r for r in summary.rows(payload())}
    assert rows["real-time factor"][2:] == ("0.60 (0.50–0.70)", "1.00 (0.90–1.10)")
    assert rows["simulator, core-s per sim-s"][1:] == ("≤ 1.0", "1.000 (0.900–1.100)", "0.500 (0.400–0.600)")
    assert rows["recorder, core-s per sim-s"][3] == "–"  # no recorder without recording
    assert rows["start to first control tick (s)"][2:] == ("3.0 (2.0–4.0)", "2.0 (1.5–2.5)")
    assert rows["load average (1 min) during the runs"][2] == "2.0 (1.0–3.0)"


def test_readme_table_replaced_between_markers_only(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text(f"# x\n\nbefore\n{summary.BEGIN}\nold table\n{summary.END}\nafter\n")
    path = summary.write(payload(), results=tmp_path / "results", readme=readme)
    text = readme.read_text()
    assert "old table" not in text and text.startswith("# x\n\nbefore\n") and text.endswith(f"{summary.END}\nafter\n")
    assert "| real-time factor | ≥ 0.5 / ≥ 0.8 | 0.60 (0.50–0.70) | 1.00 (0.90–1.10) |" in text
    summary.write(payload(), results=tmp_path / "results", readme=readme)
    assert readme.read_text() == text  # idempotent
    assert "0.0132 mm" in path.read_text() and (tmp_path / "results" / "summary.json").is_file()
    plain = tmp_path / "plain.md"
    plain.write_text("no markers\n")
    assert not summary.update_readme(payload(), plain) and plain.read_text() == "no markers\n"
