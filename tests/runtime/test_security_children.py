"""``kill -9`` of ``controller serve`` (issue 25, item 9): its planner process and the resource
tracker used to keep running (about 118 MB each); every child now ends with it."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path


def children_of(pid: int) -> list[int]:
    kids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            kids.append(int(stat.parent.name))
    return kids


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_kill_9_of_serve_takes_the_planner_and_the_resource_tracker_with_it(tmp_path):
    (tmp_path / "programs").mkdir()
    proc = subprocess.Popen([sys.executable, "-m", "controller", "serve", "--port", "0",
                             "--programs", str(tmp_path / "programs")], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        assert "listening on 127.0.0.1:" in line, line + proc.stderr.read()
        line = proc.stdout.readline()   # the planner's process starts after: its boot figures say it is there
        assert "controller serve: started in" in line and "planner" in line, line + proc.stderr.read()
        kids = children_of(proc.pid)
        names = {pid: Path(f"/proc/{pid}/cmdline").read_bytes() for pid in kids}
        assert any(b"resource_tracker" in n for n in names.values()), names
        assert len(kids) >= 3, f"the kernel, the planner and the tracker: {names}"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and any(alive(k) for k in kids):
            time.sleep(0.1)
        left = {k: names[k][:80] for k in kids if alive(k)}
        assert not left, f"children left running after kill -9: {left}"
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.communicate(timeout=10)
