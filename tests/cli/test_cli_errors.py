"""The ``controller`` command's edges as a new user meets them: program names, one-line errors
with exit codes, one unit for the period, output files checked first and written with the umask."""

import os
import shutil
import signal
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from controller.cli import main
from controller.cli_support import parse_period
from controller.language.files import write_atomic

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def cell_dir(tmp_path, monkeypatch):
    """A working folder with the shipped programs in ./programs and, as after the README's
    ``controller experiment lemniscate --out lemniscate``, a folder ./lemniscate."""
    shutil.copytree(ROOT / "programs", tmp_path / "programs")
    (tmp_path / "lemniscate").mkdir()
    (tmp_path / "lemniscate" / "metrics.md").write_text("# not a program\n")
    (tmp_path / "empty").mkdir()
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.fixture
def readonly(tmp_path):
    """A folder nobody may create files in (root ignores permission bits: sysfs then)."""
    if os.geteuid() == 0:
        yield Path("/sys")
        return
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    yield folder
    folder.chmod(0o755)


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


# --- item 3: a program argument resolves one way everywhere -----------------------------------


def test_a_name_is_the_program_never_the_folder_of_the_same_name(cell_dir, capsys, tmp_path):
    code, out, err = run(capsys, "check", "lemniscate")
    assert code == 0 and out.splitlines() == ["programs/lemniscate.prg: ok", "1 program checked, 0 with errors"]
    code, out, _ = run(capsys, "plan", "lemniscate", "--out", tmp_path / "t.txt")
    assert code == 0 and out.startswith("programs/lemniscate.prg: 2 motions planned")
    code, out, err = run(capsys, "check", "programs")
    assert code == 0 and out.splitlines()[-1] == "4 programs checked, 0 with errors"


def test_run_resolves_a_name_like_check_and_plan(cell_dir, capsys):
    code, out, err = run(capsys, "run", "lemniscate", "--no-cell")
    assert code == 0 and "lemniscate: done" in out, err


@pytest.mark.parametrize("argv, code, message", [
    (["check", "empty"], 1, "controller check: error: empty: no .prg programs in this folder; give "
                            "program files, names in ./programs or a folder of programs"),
    (["check", "empty/"], 1, "controller check: error: empty: no .prg programs in this folder"),
    (["check", "nothing"], 1, "controller check: error: no program nothing: there is no "
                              "programs/nothing.prg (programs there: cell, lemniscate, palletise, "
                              "pick_place); give a .prg file or one of those names"),
    (["plan", "nothing", "--out", "t.txt"], 1, "controller plan: error: no program nothing: there is no "
                                               "programs/nothing.prg"),
    (["run", "nothing"], 1, "controller run: error: no program nothing: there is no programs/nothing.prg"),
    (["run", "./lemniscate"], 1, "controller run: error: ./lemniscate: is a folder, not a program"),
    (["run", "missing/x.prg"], 1, "controller run: error: missing/x.prg: no such program file"),
])
def test_program_arguments_that_name_nothing(cell_dir, capsys, argv, code, message):
    got, out, err = run(capsys, *argv)
    assert got == code and err.count("\n") == 1 and err.startswith(message), err


# --- item 4: every failure is one line on stderr, exit 1 (2 for usage) ------------------------


@pytest.mark.parametrize("argv, code, message", [
    (["serve", "--port", "99999"], 2, "controller serve: error: --port 99999: give a TCP port from 1 to 65535"),
    (["ik", "420", "100", "715", "0", "0", "nan"], 2,
     "controller ik: error: argument P: 'nan' is not a finite number; give a finite value"),
    (["ik", "420", "100", "715", "0", "0", "inf"], 2, "controller ik: error: argument P: 'inf' is not a finite number"),
    (["ik", "420", "100", "715", "0", "0", "0", "--near", "0", "0", "0", "0", "inf", "0"], 2,
     "controller ik: error: argument --near: 'inf' is not a finite number"),
    (["fk", "0", "0", "0", "0", "nan", "0"], 2, "controller fk: error: argument J: 'nan' is not a finite number"),
    (["fk", "0", "0", "0"], 2, "controller fk: error: six joint values are needed (J1 J2 J3 J4 J5 J6 in "
                               "degrees), got 3"),
    (["run", "lemniscate", "--override", "nan"], 2, "controller run: error: argument --override: 'nan' is not a finite number"),
    (["run", "lemniscate", "--input", "17=ON"], 2, "controller run: error: --input '17=ON': write N=ON or N=OFF"),
    (["run", "lemniscate", "--input", "2=ON"], 2, "controller run: error: --input 2: DI[2] is driven by the "
                                                   "cell file programs/cell.yaml; drop the --input or give --no-cell"),
    (["run", "lemniscate", "--cell", "nope.yaml"], 1, "controller run: error: nope.yaml: no such cell file"),
    (["run", "lemniscate", "--out", "t.dat"], 1, "controller run: error: --out t.dat: the trajectory file must "
                                                 "end in .txt or .csv"),
    (["plan", "lemniscate", "--out", "programs/cell.prg/t.txt"], 1,
     "controller plan: error: --out programs/cell.prg/t.txt: programs/cell.prg is a file, not a folder"),
    (["nosuch"], 2, "controller: error: argument COMMAND: invalid choice: 'nosuch'"),
])
def test_usage_and_input_errors_are_one_line(cell_dir, capsys, argv, code, message):
    got, out, err = run(capsys, *argv)
    assert got == code and err.count("\n") == 1 and err.startswith(message), err


@pytest.mark.parametrize("argv, option, target", [
    (["experiment", "lemniscate", "--out", "{ro}/lem"], "--out", "{ro}/lem"),
    (["run", "lemniscate", "--out", "{ro}/t.txt"], "--out", "{ro}/t.txt"),
    (["run", "lemniscate", "--alarm-log", "{ro}/alarms.log"], "--alarm-log", "{ro}/alarms.log"),
    (["run", "lemniscate", "--bus-log", "{ro}/bus.asc"], "--bus-log", "{ro}/bus.asc"),
    (["serve", "--alarm-log", "{ro}/alarms.log"], "--alarm-log", "{ro}/alarms.log"),
    (["plan", "lemniscate", "--out", "{ro}/t.csv"], "--out", "{ro}/t.csv"),
    (["robot", "urdf", "-o", "{ro}/sr4c.urdf"], "-o", "{ro}/sr4c.urdf"),
    (["bus", "demo", "--log", "{ro}/bus.log"], "--log", "{ro}/bus.log"),
])
def test_an_output_nobody_may_write_fails_before_the_work(cell_dir, readonly, capsys, argv, option, target):
    argv = [a.format(ro=readonly) for a in argv]
    got, out, err = run(capsys, *argv)
    target = target.format(ro=readonly)
    assert got == 1 and out == "" and err.count("\n") == 1, err   # nothing ran, nothing printed
    verb = "cannot create the folder" if argv[0] == "experiment" else "cannot write there"
    assert err.startswith(f"controller {argv[0]}: error: {option} {target}: {verb} ("), err
    assert err.rstrip().endswith("you can write to"), err


def _serve(*args, **kwargs):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    # -X faulthandler: a serve that hangs can be made to print every thread's stack (SIGABRT)
    return subprocess.Popen([sys.executable, "-X", "faulthandler", "-m", "controller", "serve", *args], cwd=ROOT,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kwargs)


def _stacks_of_a_hang(proc) -> str:
    """Every thread's stack of a serve that did not stop (it dies printing them)."""
    proc.send_signal(signal.SIGABRT)
    try:
        return proc.communicate(timeout=20)[1]
    except subprocess.TimeoutExpired:
        return "(no stacks: it did not die on SIGABRT either)"


def test_serve_on_a_port_in_use_says_so_in_one_line():
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        proc = _serve("--port", str(port))
        out, err = proc.communicate(timeout=120)
    assert proc.returncode == 1, err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"controller serve: error: cannot listen on 127.0.0.1:{port}")
    assert "already in use" in lines[0].lower() and "--port" in lines[0]


def test_ctrl_c_stops_serve_with_one_word_and_exit_0():
    proc = _serve("--port", "0", start_new_session=True)
    try:
        line = proc.stdout.readline()
        assert "listening on 127.0.0.1:" in line, proc.stderr.read()
        line = proc.stdout.readline()   # the planning process is up (it starts after "listening")
        assert "controller serve: started in" in line, proc.stderr.read()
        os.killpg(proc.pid, signal.SIGINT)   # what Ctrl-C in a terminal does: the whole group
        try:
            out, err = proc.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            pytest.fail("serve did not stop within 60 s of Ctrl-C; its threads:\n" + _stacks_of_a_hang(proc))
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert out.strip().splitlines()[-1] == "controller serve: stopped"
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err


# --- item 5: one unit for the period, CSV by suffix, fk's limits, file modes --------------------


@pytest.mark.parametrize("text, seconds", [("4", 0.004), ("4ms", 0.004), ("0.004s", 0.004),
                                           ("16 ms", 0.016), ("1", 0.001), (" 8MS ", 0.008)])
def test_a_period_is_ms_unless_it_says_s(text, seconds):
    assert parse_period(text) == pytest.approx(seconds)


@pytest.mark.parametrize("argv", [
    ["run", "lemniscate", "--period", "0.004"], ["plan", "lemniscate", "--out", "t.txt", "--period", "40"],
    ["serve", "--period", "0.5s"], ["experiment", "lemniscate", "--out", "x", "--period", "0"],
    ["bus", "demo", "--period", "20ms"], ["run", "lemniscate", "--period", "nan"],
])
def test_a_period_out_of_range_is_a_usage_error_naming_the_unit(cell_dir, capsys, argv):
    got, out, err = run(capsys, *argv)
    assert got == 2 and err.count("\n") == 1
    assert "--period must be 1 to 16 ms" in err or "not a period; write 4ms or 0.004s" in err, err


def test_every_period_option_says_what_a_plain_number_means(capsys):
    for argv in (["run"], ["plan"], ["serve"], ["experiment", "lemniscate"], ["bus", "demo"]):
        assert main([*argv, "--help"]) == 0
        assert "a plain number is ms" in " ".join(capsys.readouterr().out.split())


def test_the_same_period_written_three_ways_plans_the_same(cell_dir, capsys, tmp_path):
    sizes = []
    for text in ("8", "8ms", "0.008s"):
        out = tmp_path / f"t{len(sizes)}.txt"
        assert main(["plan", "lemniscate", "--out", str(out), "--period", text]) == 0
        sizes.append(np.loadtxt(out).shape)
    capsys.readouterr()
    assert sizes[0] == sizes[1] == sizes[2]


def test_bus_load_takes_periods_with_units(capsys):
    code, out, _ = run(capsys, "bus", "load", "4ms", "0.002s", "1")
    rows = out.splitlines()[2:]
    assert code == 0 and [r.split()[0] for r in rows] == ["4", "2", "1"]


def test_plan_writes_csv_for_a_csv_name(cell_dir, capsys, tmp_path):
    out = tmp_path / "x.csv"
    assert main(["plan", "lemniscate", "--out", str(out)]) == 0
    header = out.read_text().splitlines()[0]
    assert header.startswith("t_s,q1_deg,")
    data = np.loadtxt(out, delimiter=",", skiprows=1, usecols=range(7))
    assert data.shape[0] > 1000


def test_fk_warns_outside_the_limits_and_still_answers(capsys):
    code, out, err = run(capsys, "fk", "0", "0", "0", "0", "1000", "0")
    assert code == 0 and len(out.splitlines()) == 2
    assert err.splitlines() == ["controller fk: warning: J5 = 1000 deg is outside its limits -30 to 200 deg; "
                                "the robot cannot reach this pose with these joints"]
    code, out, err = run(capsys, "fk", "0", "0", "0", "0", "30", "0")
    assert code == 0 and err == ""


@pytest.mark.parametrize("mask", [0o022, 0o027])
def test_output_files_get_the_users_umask(cell_dir, capsys, tmp_path, mask):
    old = os.umask(mask)
    try:
        assert main(["plan", "lemniscate", "--out", str(tmp_path / "t.txt")]) == 0
        assert main(["robot", "urdf", "-o", str(tmp_path / "r.urdf")]) == 0
        write_atomic(tmp_path / "new.prg", "PROGRAM new\nEND\n")
        (tmp_path / "plain.txt").write_text("x")          # what open() gives, as figures get
    finally:
        os.umask(old)
    capsys.readouterr()
    modes = {name: (tmp_path / name).stat().st_mode & 0o777 for name in ("t.txt", "r.urdf", "new.prg", "plain.txt")}
    assert set(modes.values()) == {0o666 & ~mask}, modes
