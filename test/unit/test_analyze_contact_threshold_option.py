"""analyze --contact-threshold N: the end-effector is in contact where |f| > N.  With 50 N on the
core scenario bag, the first and last contact times and the number of contact samples are those
of the bag's own wrenches above 50 N (|f| read from the bag: the same in every frame), which
differ from the default 1 N's."""

import numpy as np
from analyze_options_harness import CONTACT_THRESHOLD, analysed_with_options, bag_wrenches, core_bag


def test_contact_threshold_sets_the_contact_phase(tmp_path_factory):
    metrics = analysed_with_options(tmp_path_factory)
    stamps, forces = bag_wrenches(core_bag(tmp_path_factory))
    magnitude = np.linalg.norm(forces, axis=1)
    above = np.flatnonzero(magnitude > CONTACT_THRESHOLD)
    above_default = np.flatnonzero(magnitude > 1.0)
    assert above.size and above[0] > above_default[0] and above.size < above_default.size
    t0 = metrics["time_origin_ns"]
    assert metrics["first_contact_time_s"] == (stamps[above[0]] - t0) / 1e9
    assert metrics["last_contact_time_s"] == (stamps[above[-1]] - t0) / 1e9
    assert metrics["contact_force"]["contact_samples"] == above.size
    assert metrics["analysis"]["contact_threshold_N"] == CONTACT_THRESHOLD
