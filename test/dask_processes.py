"""A Dask scheduler and workers started as processes on 127.0.0.1 (``python -m dask``), for
the sweep's tests of an existing cluster; every process is stopped by :meth:`close`."""

from __future__ import annotations

import json
import subprocess
import sys
import time


class DaskProcesses:
    def __init__(self, folder):
        self.folder = folder
        self.scheduler_file = folder / "scheduler.json"
        self.procs = []
        self.address = None

    def _start(self, name, args):
        log = open(self.folder / f"{name}.log", "w")
        proc = subprocess.Popen([sys.executable, "-m", "dask", *args], stdin=subprocess.DEVNULL,
                                stdout=log, stderr=subprocess.STDOUT)
        log.close()
        self.procs.append(proc)
        return proc

    def start_scheduler(self, timeout: float = 60.0) -> str:
        """The scheduler's address, once it has written its scheduler file."""
        proc = self._start("scheduler", ["scheduler", "--host", "127.0.0.1", "--port", "0",
                                         "--no-dashboard", "--scheduler-file",
                                         str(self.scheduler_file)])
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if proc.poll() is not None:
                raise RuntimeError(f"dask scheduler exited: {self.log('scheduler')}")
            try:
                self.address = json.loads(self.scheduler_file.read_text())["address"]
                return self.address
            except (OSError, ValueError, KeyError):
                time.sleep(0.05)  # the file is written once the scheduler listens
        raise RuntimeError(f"no scheduler file after {timeout} s: {self.log('scheduler')}")

    def start_worker(self, name: str):
        """A worker process without a nanny (killed, it stays dead), one thread."""
        return self._start(name, ["worker", "--scheduler-file", str(self.scheduler_file),
                                  "--nthreads", "1", "--no-nanny", "--no-dashboard",
                                  "--name", name])

    def wait_for_workers(self, count: int, timeout: float = 90.0):
        from dask.distributed import Client

        with Client(self.address, timeout="30s") as client:
            client.wait_for_workers(count, timeout=timeout)

    def log(self, name: str) -> str:
        path = self.folder / f"{name}.log"
        return path.read_text()[-3000:] if path.exists() else ""

    def close(self):
        """The workers first (each waited for), then the scheduler: a worker whose scheduler
        went first may hang in its own close."""
        for proc in reversed(self.procs):  # the scheduler was started first
            if proc.poll() is None:
                proc.terminate()
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
