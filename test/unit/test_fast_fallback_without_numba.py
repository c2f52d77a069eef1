"""Without numba the tick runs the numpy versions of the same code, and gives the same torques.

Two ways to lose numba: ``DDARM_IDIC_NO_JIT=1`` (the fast-path tests are run again under
it, in a subprocess, since the choice is made at import) and numba not importable at all
(a subprocess where ``import numba`` fails computes ticks, compared with this process).
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.model import load_arm_model

TEST_DIR = Path(__file__).resolve().parent
FAST_PATH_TESTS = [
    "test_idic_terms_match_reference.py",
    "test_fast_idic_terms_generic_sizes.py",
    "test_fast_controller_tick_matches_reference.py",
    "test_fast_chain_derivatives.py",
    "test_fast_small_linalg_matches_numpy.py",
    "test_fast_singular_arm_raises.py",
]

TICKS = """
import json, sys
import numpy as np
from ddarm_idic.core import small_linalg
from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.model import load_arm_model

assert not small_linalg.JIT_ENABLED
controller = IdicController(load_arm_model())
taus = []
for q, dq, f, x_d in json.loads(sys.argv[1]):
    reference = TaskReference(np.array(x_d), np.array([0.1, -0.1]), np.array([0.5, 0.2]))
    taus.append(controller.compute(np.array(q), np.array(dq), np.array(f), reference).tau.tolist())
print(json.dumps(taus))
"""


def environment(**extra):
    env = dict(os.environ)
    env.pop("DDARM_IDIC_NO_JIT", None)
    env.update(extra)
    return env


def test_fast_path_tests_pass_with_jit_disabled():
    result = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *FAST_PATH_TESTS],
        cwd=TEST_DIR, env=environment(DDARM_IDIC_NO_JIT="1"), capture_output=True, text=True, timeout=600,
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    assert " passed" in result.stdout and "failed" not in result.stdout


def test_ticks_without_numba_importable_equal_this_process():
    rng = np.random.default_rng(51)
    states = [
        (q.tolist(), rng.normal(size=3).tolist(), [rng.uniform(0, 40), 0.0], [0.55, 0.2])
        for q in np.array([1.2, -1.9, -1.1]) + 0.05 * rng.normal(size=(5, 3))
    ]
    blocker = "import sys; sys.modules['numba'] = None\n"  # makes `import numba` raise ImportError
    result = subprocess.run(
        [sys.executable, "-c", blocker + TICKS, json.dumps(states)],
        env=environment(), capture_output=True, text=True, timeout=300,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    taus_without = np.array(json.loads(result.stdout))
    controller = IdicController(load_arm_model())
    taus_here = np.array([
        controller.compute(
            np.array(q), np.array(dq), np.array(f),
            TaskReference(np.array(x_d), np.array([0.1, -0.1]), np.array([0.5, 0.2])),
        ).tau
        for q, dq, f, x_d in states
    ])
    np.testing.assert_allclose(taus_without, taus_here, rtol=1e-10, atol=1e-9)
