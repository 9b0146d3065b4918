"""Bad command lines are refused before any job runs, saying what to write; the cache key
follows every file and option that decides a run (no run needed to check that)."""

from __future__ import annotations

import json

import pytest

from controller.batch import RunSettings, find_programs, make_jobs
from controller.batch.cache import job_key
from controller.batch.progress import Progress
from controller.cli import main

CALLER = "PROGRAM main\n  CALL sub\nEND\n"
SUB = "PROGRAM sub\n  MOVJ HOME VJ=50% FINE\nEND\n\nPOINTS\n  HOME = JOINT(0, 0, 0, 0, 30, 0)\n"


@pytest.mark.parametrize("argv, message", [
    (["--override", "nan"], "--override: 'nan' is not a finite number"),
    (["--override", "50,150"], "--override 150: use 1 to 100 (%)"),
    (["--payload", "4:1"], "--payload 4:1: give MASS or MASS:CX:CY:CZ"),
    (["--payload", "500"], "--payload 500: the mass is 0 to 100 kg"),
    (["--payload", "1:0:0:1e9"], "the centre of gravity is within 2000 mm"),
    (["--plant", "steam"], "--plant steam: give one of inertia, dynamics"),
    (["--robot", "nosuch"], "no robot named 'nosuch'"),
    (["--override", ",".join(str(v) for v in range(1, 80))], "--override: at most 64 values"),
    (["--scheduler", "nowhere"], "--scheduler 'nowhere': give the scheduler's address"),
    (["--workers", "0"], "--workers 0: give 1 to 256"),
    (["--slower", "fast"], "--slower fast: give a share such as 5% or 0.05"),
    (["--cache", "c", "--no-cache"], "--cache and --no-cache contradict each other"),
    (["--cell", "nope.yaml"], "nope.yaml"),
    (["--timeout", "0"], "--timeout 0: give 0 < seconds"),
    (["--time-limit", "-1"], "--time-limit -1: give 0 < seconds"),
])
def test_bad_options_are_refused_before_anything_runs(tmp_path, capsys, argv, message):
    (tmp_path / "main.prg").write_text(CALLER)
    (tmp_path / "sub.prg").write_text(SUB)
    code = main(["batch", str(tmp_path), "--quiet", "--no-cache", *argv])
    err = capsys.readouterr().err
    # a command line that cannot work exits 2 (README); a robot or cell file that is not there, 1
    expected = 1 if argv[0] in ("--robot", "--cell") else 2
    assert code == expected and err.startswith("controller batch: error: ") and message in err, err


def test_bad_programs_and_baselines_are_refused(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    assert main(["batch", str(tmp_path / "empty"), "--no-cache"]) == 1
    assert "a folder without programs (.prg files)" in capsys.readouterr().err
    (tmp_path / "main.prg").write_text(CALLER)
    base = tmp_path / "base.json"
    base.write_text(json.dumps({"jobs": "x"}))
    assert main(["batch", str(tmp_path / "main.prg"), "--no-cache", "--baseline", str(base)]) == 1
    assert f"{base}: not a batch results file" in capsys.readouterr().err


def _key(folder, axes=None, **settings) -> str:
    (job,) = make_jobs(find_programs([str(folder / "main.prg")]), axes or {}, RunSettings(**settings))
    return job_key(job, "1.0+test")


def test_the_key_follows_what_decides_the_run(tmp_path):
    (tmp_path / "main.prg").write_text(CALLER)
    (tmp_path / "sub.prg").write_text(SUB)
    (tmp_path / "other.prg").write_text(SUB.replace("sub", "other"))
    keys = [_key(tmp_path)]
    assert _key(tmp_path) == keys[0]                                 # the same job: the same key
    (tmp_path / "other.prg").write_text(SUB.replace("sub", "other") + "; edited\n")
    assert _key(tmp_path) == keys[0]                                 # a program it does not CALL
    (tmp_path / "sub.prg").write_text(SUB.replace("JOINT(0, 0, 0, 0, 30, 0)", "JOINT(1, 0, 0, 0, 30, 0)"))
    keys.append(_key(tmp_path))                                      # a point of a CALLed program
    (tmp_path / "tools.yaml").write_text("tools:\n  gripper: [0, 0, 100, 0, 0, 0]\n")
    keys.append(_key(tmp_path))                                      # the folder's tools
    (tmp_path / "cell.yaml").write_text("rules:\n  - pulse: DI[1]\n    every: 4s\n    width: 1s\n")
    keys.append(_key(tmp_path))                                      # the cell file
    keys.append(_key(tmp_path, {"override": [50.0]}))                # an option
    keys.append(_key(tmp_path, timeout=10.0))
    keys.append(_key(tmp_path, {"payload": [(4.0, 0.0, 0.0, 60.0)]}))
    (job,) = make_jobs(find_programs([str(tmp_path / "main.prg")]), {}, RunSettings())
    keys.append(job_key(job, "1.0+other"))                           # the product
    assert len(set(keys)) == len(keys)
    assert [name for name, _ in job.bundle.programs] == ["main.prg", "sub.prg", "tools.yaml"]
    assert job.bundle.cell is not None and job.bundle.cell[0] == str(tmp_path / "cell.yaml")


def test_progress_says_done_running_failed_and_time_left():
    p = Progress(total=10, to_run=8, started=0.0)
    p.finished(True, cached=True)
    p.finished(True, cached=True)
    assert p.time_left() is None and "time left unknown" in p.line()
    p.finished(False)
    p.running = 2
    assert p.time_left(now=5.0) == pytest.approx(35.0)                # 5 s for 1 job, 7 to go
    assert p.line().startswith("batch: 3/10 done, 2 cached, 2 running, 1 failed, ")


def test_the_bus_log_digest_is_of_the_frames_in_time_order(tmp_path):
    from controller.batch.adapter import bus_log_digest

    lines = [f"({i * 0.000111:.6f}) can0 581#60{i:02X}600000000000 R\n" for i in range(5000)]
    swapped = lines[:33] + [lines[34], lines[33]] + lines[35:]   # as the start-up SDO lines may stand
    changed = lines[:4000] + ["(0.444000) can0 581#6000000000000001 R\n"] + lines[4001:]
    digests = []
    for name, text in (("a", lines), ("b", swapped), ("c", changed)):
        (tmp_path / f"{name}.log").write_text("".join(text))
        digests.append(bus_log_digest(tmp_path / f"{name}.log"))
    assert digests[0] == digests[1] != digests[2]
    assert bus_log_digest(tmp_path / "missing.log") is None
