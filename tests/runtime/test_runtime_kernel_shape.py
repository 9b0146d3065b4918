"""The cabinet's shape: a motion kernel no session can starve, late cycles as warnings, small modules."""

from __future__ import annotations

import ast
import os
import time
from pathlib import Path
from types import SimpleNamespace

import pytest

from controller.runtime import VirtualController
from controller.runtime.kernel import alarm_list as codes
from controller.runtime.kernel.safety import LATE_WINDOW

REPO = Path(__file__).resolve().parents[2]


def test_a_late_cycle_is_a_warning_and_a_window_of_them_an_alarm(cabinet):
    safety, kernel = cabinet.kernel.safety, cabinet.kernel
    logs = []
    cabinet.connect().subscribe(lambda e: logs.append(e) if e.kind == "log" else None)

    def count(late: bool) -> None:
        """One cycle's count, and what the monitor found carried out by the kernel (the
        owner of the alarm list), as its cycle does."""
        verdict = safety.count_late(SimpleNamespace(late=late))
        if verdict is not None:
            kernel.carry_out(verdict)

    for _ in range(LATE_WINDOW - 1):
        count(True)
    count(False)
    assert not kernel.alarms.active(), "late cycles below the window raise no alarm"
    assert safety.late_cycles == LATE_WINDOW - 1
    assert sum("late cycle" in e.data["text"] for e in logs) == 1, "one warning line, not one per cycle"
    for _ in range(LATE_WINDOW):
        count(True)
    late = [a for a in kernel.alarms.active() if a.code == codes.LATE_CYCLE]
    assert len(late) == 1 and late[0].severity == "warning"
    assert f"{LATE_WINDOW} periods in a row" in late[0].text
    assert cabinet.kernel.machine.state.value == "servo_off", "a late-cycle alarm does not stop the cabinet"


def test_statistics_name_the_commands_that_held_the_kernel_longest(op):
    op.ready(mode="T2")
    op.ok("set_override", percent=50)
    slowest = op.ok("get_statistics")["slowest_commands"]
    names = [row["command"] for row in slowest]
    assert "servo_on" in names and "set_override" in names
    walls = [row["longest_ms"][0] for row in slowest]
    assert walls == sorted(walls, reverse=True), "longest first"
    servo_on = slowest[names.index("servo_on")]
    assert servo_on["runs"] >= 1 and servo_on["longest_ms"][0] > 0


def test_snapshot_says_why_the_program_was_held(op, cabinet):
    op.ready(mode="T2")
    op.ok("load_program", program="moves")
    op.ok("run")
    op.advance(0.3)
    op.hold_enabling = False          # the pendant stops refreshing: the watchdog drops the switch
    op.advance(0.6)
    snap = op.ok("get_state")
    assert snap["state"] == "held" and snap["enabling"] == "released"
    assert snap["enabling_reason"] == "watchdog"
    assert "watchdog" in snap["hold_reason"]


@pytest.mark.slow
def test_realtime_kernel_runs_apart_and_a_big_check_does_not_starve_it(tmp_path):
    programs = tmp_path / "programs"
    programs.mkdir()
    with VirtualController("sr4c", programs_dir=programs, clock="realtime",
                           channel=f"rt-shape-{os.getpid()}") as cabinet:
        observer = cabinet.connect()
        stats0 = observer.command("get_statistics").data
        assert stats0["pid"] != os.getpid(), "the kernel runs in a process of its own"
        # its threads: the cycle, the pipe's receiver, the event sender, the drives' watchdog; no
        # BLAS pool at normal priority that a cycle could wait behind
        tasks = Path(f"/proc/{stats0['pid']}/task")
        assert len(list(tasks.iterdir())) == 4
        policies = [int((t / "stat").read_text().rsplit(")", 1)[1].split()[38]) for t in tasks.iterdir()]
        if policies[0] == os.SCHED_FIFO:      # granted (root): then to every thread of the kernel
            assert set(policies) == {os.SCHED_FIFO}
        time.sleep(1.0)
        assert observer.command("get_state").data["alarms"] == [], "no alarm at start-up"
        text = "PROGRAM big\n" + "  MOVJ P1 VJ=10% FINE\n" * 30_000 + "END\n\nPOINTS\n  P1 = JOINT(0, 0, 0, 0, 30, 0)\n"
        before = observer.command("get_statistics").data
        reply = observer.command("check_program", text=text)       # an observer, seconds of checking
        assert reply.ok and reply.data["errors"] == []
        after = observer.command("get_statistics").data
        snap = observer.command("get_state").data
        assert snap["state"] == "servo_off" and not [a for a in snap["alarms"] if a["severity"] == "fault"]
        elapsed = after["time"] - before["time"]
        assert after["cycles"] - before["cycles"] >= 0.9 * elapsed / cabinet.period, "the cycles kept coming"


def test_the_alarm_list_has_one_owner():
    """Only the motion kernel writes its alarm list (raise, acknowledge, reset): the safety
    monitor and the supervisor return what to raise (``Verdict.alarms``, ``AlarmNote``)."""
    writers = {"raise_alarm", "raise_note", "acknowledge", "reset"}
    found = []
    for path in sorted((REPO / "controller").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if (isinstance(node, ast.Attribute) and node.attr in writers and isinstance(node.value, ast.Attribute)
                    and node.value.attr == "alarms" and path.name != "motion_kernel.py"):
                owner = node.value.value
                if not (isinstance(owner, ast.Name) and owner.id == "self"):   # another object's list
                    found.append(f"{path.relative_to(REPO)}:{node.lineno}")
    assert not found, "the kernel's alarm list written outside the kernel: " + ", ".join(found)
    kernel_file = (REPO / "controller" / "runtime" / "kernel" / "motion_kernel.py").read_text()
    assert "self.alarms.raise_note(" in kernel_file


def _runtime_modules():
    return sorted((REPO / "controller" / "runtime").rglob("*.py"))


@pytest.mark.parametrize("path", _runtime_modules(), ids=lambda p: str(p.relative_to(REPO / "controller" / "runtime")))
def test_no_runtime_module_is_over_400_lines(path):
    assert len(path.read_text().splitlines()) <= 400, f"{path.name}: split it by responsibility"


def _unit(root: Path, dotted: list[str]) -> str | None:
    """The package (``runtime``) or root-level module (``errors``) a ``controller.*`` name is in."""
    if len(dotted) < 2 or dotted[0] != "controller":
        return None
    if (root / dotted[1]).is_dir() or (root / f"{dotted[1]}.py").is_file():
        return dotted[1]
    return None


def test_no_import_cycle_between_packages():
    """controller's sub-packages and its root-level modules (errors, cli_support, ...) import one
    another in one direction only."""
    root = REPO / "controller"
    graph: dict[str, set[str]] = {}
    for path in root.rglob("*.py"):
        rel = path.relative_to(root).parts
        if rel == ("__init__.py",):
            continue
        package = rel[0] if len(rel) > 1 else path.stem
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module] if node.module != "controller" else \
                    [f"controller.{a.name}" for a in node.names]
            for name in names:
                unit = _unit(root, name.split("."))
                if unit is not None and unit != package:
                    graph.setdefault(package, set()).add(unit)

    def cycle_from(start, node, seen):
        for nxt in graph.get(node, ()):
            if nxt == start:
                return seen + [nxt]
            if nxt not in seen:
                found = cycle_from(start, nxt, seen + [nxt])
                if found:
                    return found
        return None

    for package in graph:
        found = cycle_from(package, package, [package])
        assert found is None, "import cycle: " + " -> ".join(found)


def test_a_real_bus_replaces_the_plant_in_the_cell_root(robot_name="sr4c"):
    """The composition root builds emulated drives only on the virtual interface; on another
    interface it opens that bus for real drives (here absent: a one-line error naming it)."""
    import subprocess
    import sys

    if Path("/sys/class/net/vcan0").exists():
        pytest.skip("vcan0 exists: this test shows the error of a missing interface")
    proc = subprocess.run([sys.executable, "-m", "controller", "serve", "--port", "0", "--interface", "socketcan",
                           "--channel", "vcan0"], capture_output=True, text=True, timeout=60, cwd=REPO)
    assert proc.returncode == 1
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "socketcan" in lines[0] and "vcan0" in lines[0], proc.stderr
