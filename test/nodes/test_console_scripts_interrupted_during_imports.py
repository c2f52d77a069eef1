"""A Ctrl-C while a console script is still importing (``import pinocchio`` and the like, half a
second or more before a node exists) ends it quietly: exit code 130, nothing on stderr, no
traceback. For every console script of setup.py: a stand-in of a module it imports (pinocchio;
bringup, which imports no Pinocchio: argparse) is put first on PYTHONPATH; it says it is being
imported and then waits, and the test sends SIGINT to the script once it has said so, so the
signal lands inside that import whatever the machine's speed."""

import os
import signal
import subprocess

import pytest
from conftest import console_scripts, executable

MARKER = "stand-in import waiting"
STAND_IN = f"""import os, time
os.write(2, b"{MARKER}\\n")
while True:  # a Ctrl-C raises KeyboardInterrupt here, inside the script's import
    time.sleep(0.1)
"""




@pytest.mark.parametrize("name", console_scripts())
def test_ctrl_c_during_the_imports_exits_130_quietly(name, ros_env, tmp_path):
    module = "argparse" if name == "bringup" else "pinocchio"
    (tmp_path / f"{module}.py").write_text(STAND_IN)
    env = dict(ros_env, PYTHONPATH=os.pathsep.join(
        [str(tmp_path)] + [p for p in ros_env.get("PYTHONPATH", "").split(os.pathsep) if p]))
    # SIGINT as a terminal leaves it (a suite started in the background by a non-interactive
    # shell inherits it ignored: Python then installs no handler and Ctrl-C does nothing)
    proc = subprocess.Popen([executable(name)], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        first = proc.stderr.readline()  # blocks until the stand-in is being imported
        assert first.strip() == MARKER, first + proc.stderr.read()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, (proc.returncode, err)
    assert "Traceback" not in err + out and err == "" and out == "", (out, err)
