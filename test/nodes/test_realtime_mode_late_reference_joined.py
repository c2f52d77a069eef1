"""A reference that starts 1 s before it reaches the controller (a late node, slow discovery),
against fake_arm_driver in real time: joined from the arm, not jumped to: peak end-effector speed
<= 0.6 m/s (measured 0.55; jumping to the path, with joining off, gave 0.64 m/s), no step between
consecutive commands above 10 N m before contact (measured 0.8 N m; jumping gave 13.8 N m), and
the path tracked once the join has ended (within 1 mm; measured 0.14 mm: docs/real_arm.md)."""

from realtime_runs import fifo_priorities, run_once


def test_late_reference_is_joined_smoothly(ros_env, tmp_path):
    figures = run_once(ros_env, tmp_path, "fake", late=1.0, after_contact=0.3, fifo=fifo_priorities())
    info = {k: v for k, v in figures.items() if k != "driver_summary"}
    print(info)
    assert figures["exit_codes"] == [0, 0] and not figures["tracebacks"], info
    assert figures["join_duration_s"] is not None and figures["reference_first_used_late_s"] >= 1.0, info
    assert figures["peak_speed_before_contact_m_s"] <= 0.6, info
    assert figures["max_command_step_before_contact_Nm"] <= 10.0, info
    assert figures["first_contact_s"] is not None, info
    joined = figures["reference_first_used_late_s"] + figures["join_duration_s"]
    assert joined < figures["first_contact_s"] - 0.2, info  # on the path well before the wall
    assert figures["max_free_motion_error_from_driver_states_mm"] < 1.0, info
