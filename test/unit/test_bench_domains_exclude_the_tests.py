"""A benchmark's ROS domain is locked as a test's is: a test suite beside it never joins it."""

import pytest

from bench import procs
from ddarm_idic.ros import domain_locks as domains


@pytest.fixture
def lock_dir(tmp_path, monkeypatch):
    monkeypatch.setattr(domains, "DOMAIN_LOCK_DIR", tmp_path)
    monkeypatch.setattr(procs, "_HELD_DOMAINS", {})
    monkeypatch.delenv("BENCH_ROS_DOMAIN_ID", raising=False)
    return tmp_path


def test_a_benchmarks_domain_is_refused_to_a_test(lock_dir):
    domain = int(procs.bench_env(domain_offset=5)["ROS_DOMAIN_ID"])
    assert domain in domains.DOMAIN_IDS
    assert domains.try_lock(domain) is None  # what the tests' ros_env tries first
    other, handle = domains.acquire_domain_id()
    try:
        assert other != domain
    finally:
        handle.close()
    with pytest.raises(RuntimeError, match="are locked"):
        domains.acquire_domain_id([domain])


def test_a_domain_held_by_a_test_is_skipped_by_a_benchmark(lock_dir):
    first = domains.DOMAIN_IDS[::-1][3]  # where bench_env(3) starts
    held = domains.try_lock(first)
    try:
        assert int(procs.bench_env(domain_offset=3)["ROS_DOMAIN_ID"]) != first
    finally:
        held.close()


def test_the_same_benchmark_process_reuses_its_domain(lock_dir, monkeypatch):
    monkeypatch.setenv("BENCH_ROS_DOMAIN_ID", "150")
    assert procs.bench_env(0)["ROS_DOMAIN_ID"] == procs.bench_env(1)["ROS_DOMAIN_ID"] == "150"


def test_a_fixed_domain_another_run_holds_is_an_error(lock_dir, monkeypatch):
    held = domains.try_lock(150)
    monkeypatch.setenv("BENCH_ROS_DOMAIN_ID", "150")
    try:
        with pytest.raises(RuntimeError, match="another run holds that domain"):
            procs.bench_env(0)
    finally:
        held.close()
