"""analyze --urdf: x = k(q) is recomputed with the given URDF.  A copy of the arm's URDF whose
end-effector frame sits D = 5 cm further out along the last link measures, on the core scenario
bag, a point D away from the one the controller tracked: the free-motion tracking error is D
(the offset turns with the link, so its length is D all along) instead of the tens of
micrometres with the package's URDF (test_analyze_paper_metrics.py)."""

from analyze_options_harness import TOOL_EXTENSION as D
from analyze_options_harness import analysed_with_options

TRACKING_ERROR = 1e-4  # m: bound on the run's own free-motion error (13 um measured)


def test_urdf_option_sets_the_kinematics(tmp_path_factory):
    before = analysed_with_options(tmp_path_factory)["tracking_error_m"]["before_contact"]
    assert abs(before["max"] - D) < TRACKING_ERROR, before
    assert abs(before["rms"] - D) < TRACKING_ERROR, before
