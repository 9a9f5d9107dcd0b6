"""Real trivolve servers for the tests: a coordinator and workers started
from the built binary as child processes on 127.0.0.1 (ephemeral ports,
read from what they print), stopped by the tests that start them.

The binary is $TRIVOLVE_BIN, else the workspace's target/release/trivolve,
else target/debug/trivolve.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path
from typing import List, Optional, Sequence

REPO = Path(__file__).resolve().parents[3]


def binary() -> Path:
    env = os.environ.get("TRIVOLVE_BIN")
    if env:
        return Path(env)
    for profile in ("release", "debug"):
        path = REPO / "target" / profile / "trivolve"
        if path.is_file():
            return path
    raise RuntimeError("no trivolve binary: build it (cargo build --release -p trivolve-cli) or set TRIVOLVE_BIN")


def run(args: Sequence[str], *, cwd: Optional[Path] = None, env: Optional[dict] = None, check: bool = True):
    """Runs the binary with `args`; the completed process (stdout, stderr as text)."""
    full_env = dict(os.environ)
    full_env.update(env or {})
    proc = subprocess.run([str(binary()), *args], cwd=cwd, env=full_env, capture_output=True, text=True, timeout=600)
    if check and proc.returncode != 0:
        raise AssertionError(f"trivolve {' '.join(args)} exited {proc.returncode}:\n{proc.stderr}")
    return proc


class Cluster:
    """A coordinator with `workers` workers in a fresh data directory."""

    def __init__(self, workers: int = 1, coordinator_args: Sequence[str] = (), worker_args: Sequence[str] = ()):
        self.dir = Path(tempfile.mkdtemp(prefix="trivolve-py-"))
        self.children: List[subprocess.Popen] = []
        self.logs = []
        self.coordinator_args = list(coordinator_args)
        self.url = self._start_coordinator("127.0.0.1:0", "coordinator")
        self.metrics_url = self.metrics_of("coordinator")
        for i in range(workers):
            self._spawn(
                f"worker{i}",
                ["worker", "--coordinator", self.url, "--threads", "1", "--name", f"w{i}", *worker_args],
            )

    def _start_coordinator(self, listen: str, log: str) -> str:
        self.coordinator = self._spawn(
            log,
            [
                "coordinator",
                "--listen",
                listen,
                "--data-dir",
                str(self.dir / "data"),
                "--metrics",
                "127.0.0.1:0",
                *self.coordinator_args,
            ],
        )
        # The URL is the first line of stdout; the metrics address is logged.
        line = self.coordinator.stdout.readline().strip()
        if not line.startswith(("http://", "https://")):
            self.stop()
            raise RuntimeError(f"the coordinator printed {line!r}, not its URL: {self.log(log)}")
        return line

    def stop_coordinator(self) -> None:
        """Stops the coordinator (SIGTERM), keeping its data directory."""
        self.coordinator.terminate()
        self.coordinator.wait(timeout=30)

    def start_coordinator_again(self) -> None:
        """Starts the coordinator again on its address and data directory;
        the workers dial back by themselves."""
        address = self.url.split("://", 1)[1]
        n = sum(1 for c in self.children if c.args[1] == "coordinator")
        url = self._start_coordinator(address, f"coordinator{n}")
        assert url == self.url, (url, self.url)

    def _spawn(self, name: str, args: Sequence[str]) -> subprocess.Popen:
        err = open(self.dir / f"{name}.log", "w")
        self.logs.append(err)
        proc = subprocess.Popen([str(binary()), *args], stdout=subprocess.PIPE, stderr=err, text=True, cwd=self.dir)
        self.children.append(proc)
        return proc

    def log(self, name: str) -> str:
        path = self.dir / f"{name}.log"
        return path.read_text() if path.exists() else ""

    def metrics_of(self, name: str) -> str:
        """The /metrics URL a server (started with --metrics) logged when it bound."""
        for _ in range(200):
            m = re.search(r"metrics on (http://\S+/metrics)", self.log(name))
            if m:
                return m.group(1)
            time.sleep(0.05)
        raise RuntimeError(f"{name} logged no metrics address: {self.log(name)}")

    def stop(self) -> None:
        for proc in reversed(self.children):
            if proc.poll() is None:
                proc.terminate()
        for proc in self.children:
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        for f in self.logs:
            f.close()
        shutil.rmtree(self.dir, ignore_errors=True)
