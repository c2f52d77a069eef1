"""The recorder never writes over an existing path and refuses a folder it cannot create."""

import pytest

from conftest import CONFIG, RECORDING_DEFAULTS, wait_until


def run_recorder(nodes, *params):
    args = [a for p in params for a in ("-p", p)]
    proc = nodes.start("recorder", *args)
    proc.wait(timeout=60)
    return proc.returncode, nodes.log_text(proc)


def test_existing_bag_is_not_overwritten(nodes, tmp_path):
    existing = tmp_path / "old_bag"
    existing.mkdir()
    (existing / "metadata.yaml").write_text("precious")
    code, log = run_recorder(nodes, f"output:={existing}")
    assert code != 0
    assert "exists already" in log and "never overwrites" in log
    assert (existing / "metadata.yaml").read_text() == "precious"
    assert [p.name for p in existing.iterdir()] == ["metadata.yaml"]


def test_existing_file_is_not_overwritten(nodes, tmp_path):
    existing = tmp_path / "notes.txt"
    existing.write_text("keep")
    code, log = run_recorder(nodes, f"output:={existing}")
    assert code != 0 and "exists already" in log
    assert existing.read_text() == "keep"


@pytest.mark.parametrize("parent", ["missing/deeper", "a_file/bag"])
def test_output_without_a_parent_folder_is_refused(nodes, tmp_path, parent):
    (tmp_path / "a_file").write_text("")
    target = tmp_path / parent
    code, log = run_recorder(nodes, f"output:={target}")
    assert code != 0
    assert "does not exist" in log and str(target.parent) in log
    assert not (tmp_path / "missing").exists()


def test_unknown_storage_is_refused(nodes, tmp_path):
    code, log = run_recorder(nodes, f"output:={tmp_path / 'b'}", "storage:=rosbag1")
    assert code != 0 and "storage" in log and "mcap" in log
    assert not (tmp_path / "b").exists()


def test_config_file_defaults_start_a_recorder(nodes, tmp_path):
    """The recorder section of config/ddarm_idic.yaml is valid: the node starts and stops cleanly."""
    assert "recorder:" in CONFIG.read_text()
    proc = nodes.start("recorder", "-p", f"output:={tmp_path / 'cfg'}")
    assert wait_until(lambda: RECORDING_DEFAULTS in nodes.log_text(proc), 30), nodes.log_text(proc)
    assert nodes.stop(proc) == 0
    assert (tmp_path / "cfg" / "metadata.yaml").is_file()
