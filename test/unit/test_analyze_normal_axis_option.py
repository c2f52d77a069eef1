"""analyze --normal-axis y: panel (f) and the normal-force metrics take the base-frame y
component of the contact force.  The core scenario's wall is frictionless with its normal along
x, so the force it exerts has no y component: the y peak is a small fraction of the force's peak
magnitude (read from the bag: |f| is the same in every frame), where along x it is nearly all of
it (the default, the paper's)."""

import numpy as np
from analyze_options_harness import analysed_with_options, bag_wrenches, core_bag


def test_normal_axis_selects_the_force_component(tmp_path_factory):
    metrics = analysed_with_options(tmp_path_factory)
    _, forces = bag_wrenches(core_bag(tmp_path_factory))
    peak = np.linalg.norm(forces, axis=1).max()
    assert peak > 100.0  # the core scenario pushes on the wall
    force = metrics["contact_force"]
    np.testing.assert_allclose(force["peak_magnitude_N"], peak, rtol=1e-9)
    # the rotation into the base frame is that of the nearest analysed state (100 Hz): the
    # x-wall's force shows a little along y, far from its magnitude
    assert abs(force["peak_normal_N"]) < 0.02 * peak, force
    assert abs(force["at_deepest_reference_N"]) < 0.02 * peak, force
    assert metrics["analysis"]["normal_axis"] == "y"
