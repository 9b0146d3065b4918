"""What a batch says about its jobs: a program error is one failed testcase naming
file:line:col while the others run; an unchanged batch runs nothing again; the JUnit XML is
valid; a baseline with a faster cycle time fails the batch naming the job; a job past its wall
time limit is ended and reported."""

from __future__ import annotations

import contextlib
import io
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import xmlschema

from controller.batch import RunSettings, find_programs, make_jobs, run_batch
from controller.batch.junit import junit_xml
from controller.batch.results import dump_results, load_results
from controller.cli import main

SCHEMA = Path(__file__).parent / "data" / "junit-10.xsd"
SETTINGS = RunSettings(timeout=3.0)         # controller seconds: what WAIT DI[9]=ON gets


@pytest.fixture(scope="module")
def first(client, folder):
    """The folder's programs × two overrides, run once into a fresh cache."""
    jobs = make_jobs(find_programs([str(folder)]), {"override": [50.0, 100.0]}, SETTINGS)
    cache = folder.parent / "cache"
    return jobs, cache, run_batch(jobs, cache_dir=cache, client=client)


def test_a_program_error_fails_its_testcases_and_the_others_run(first, folder):
    jobs, _, outcome = first
    by_program = {}
    for r in outcome.results:
        by_program.setdefault(Path(r.program).stem, []).append(r)
    assert [r.outcome for r in by_program["good"]] == ["done", "done"]
    bad = by_program["bad"]
    assert [r.outcome for r in bad] == ["failed", "failed"]
    assert {r.where for r in bad} == {f"{folder}/bad.prg:3:8"}
    assert all("undefined point 'NOWHERE'" in r.headline for r in bad)
    waits = by_program["waits"]
    assert [r.outcome for r in waits] == ["failed", "failed"]
    assert all(f"{folder}/waits.prg:3" in r.message and "DI[9]=ON" in r.message for r in waits)
    suites = ET.fromstring(junit_xml(outcome.results))
    cases = {(c.get("classname"), c.get("name")): c for c in suites.iter("testcase")}
    assert len(cases) == len(jobs) == 6
    failure = cases[(f"{folder}/bad.prg", "override=50")].find("failure")
    assert failure is not None and failure.get("message").startswith(f"{folder}/bad.prg:3:8: undefined point")
    assert cases[(f"{folder}/good.prg", "override=100")].find("failure") is None
    assert suites.get("tests") == "6" and suites.get("failures") == "4"


def test_junit_xml_validates_against_the_junit_schema(first):
    _, _, outcome = first
    schema = xmlschema.XMLSchema(str(SCHEMA))
    hostile = outcome.results[0].__class__(**{**outcome.results[0].to_dict(), "outcome": "failed",
                                            "message": "bad\x00\x1b[31m <&> ]]> \"quote\"", "job": "x"})
    for text in (junit_xml(outcome.results), junit_xml([hostile]), junit_xml([])):
        schema.validate(text)                      # raises XMLSchemaValidationError when not valid


def test_an_unchanged_second_batch_runs_no_job(first, client, folder):
    jobs, cache, outcome = first
    assert outcome.ran == 6 and outcome.cached == 0
    again = run_batch(make_jobs(find_programs([str(folder)]), {"override": [50.0, 100.0]}, SETTINGS),
                      cache_dir=cache, client=client)
    assert again.ran == 0 and again.cached == 6
    assert [r.facts() for r in again.results] == [r.facts() for r in outcome.results]
    # a changed point is a changed job: only that program's jobs run again
    good = folder / "good.prg"
    text = good.read_text()
    good.write_text(text.replace("JOINT(20, 10, 0, 0, 30, 0)", "JOINT(25, 10, 0, 0, 30, 0)"))
    try:
        changed = run_batch(make_jobs(find_programs([str(folder)]), {"override": [50.0, 100.0]}, SETTINGS),
                            cache_dir=cache, client=client)
    finally:
        good.write_text(text)
    assert changed.ran == 2 and changed.cached == 4
    assert all(not r.cached for r in changed.results if r.program.endswith("good.prg"))


def _cli(*args: str) -> tuple[int, str]:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["batch", *args])
    return code, out.getvalue()


def test_a_baseline_with_a_faster_cycle_time_fails_the_batch_naming_the_job(first, folder, tmp_path):
    jobs, cache, outcome = first                  # the CLI batch below is answered from this cache
    good = next(r for r in outcome.results if r.job.endswith("good.prg [override=100]"))
    faster = [r.__class__(**{**r.to_dict(), "cycle_time": r.cycle_time / 1.2}) if r is good else r
              for r in outcome.results]
    baseline = tmp_path / "baseline.json"
    baseline.write_text(dump_results(faster))
    report, junit = tmp_path / "report", tmp_path / "junit.xml"
    common = [str(folder / "good.prg"), "--override", "50,100", "--timeout", "3", "--cache", str(cache),
              "--quiet", "--report", str(report), "--junit", str(junit)]
    code, text = _cli(*common, "--baseline", str(baseline))
    assert code == 1
    assert f"baseline {good.job}: cycle time {good.cycle_time:.3f} s is 20.0 % slower" in text
    assert "from the cache, 0 ran" in text
    assert {p.name for p in report.iterdir()} >= {"results.json", "summary.md", "summary.html",
                                                  "cycle_times.png"}
    assert good.job in (report / "summary.md").read_text()
    assert (report / "cycle_times.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(load_results((report / "results.json").read_text(), "results.json")) == 2
    # against its own results the same batch passes
    code, text = _cli(*common, "--baseline", str(report / "results.json"))
    assert code == 0, text
    assert "0 regressions against the baseline" in text


def test_a_job_past_its_time_limit_is_ended_and_reported(client, tmp_path):
    programs = tmp_path / "slow"
    programs.mkdir()
    (programs / "dwell.prg").write_text("PROGRAM dwell\n  WAIT 300s\nEND\n")   # 300 s: ~20 s of wall
    jobs = make_jobs(find_programs([str(programs)]), {}, RunSettings())
    outcome = run_batch(jobs, cache_dir=tmp_path / "cache", client=client, time_limit=1.0)
    (result,) = outcome.results
    assert result.outcome == "timeout" and "time limit of 1 s" in result.message
    assert not any((tmp_path / "cache").rglob("*.json"))          # a machine fact: not cached
    client.wait_for_workers(2, timeout=120)                       # its worker was restarted
    assert ET.fromstring(junit_xml([result])).find(".//error") is not None


def test_results_files_are_refused_when_they_are_not_results(tmp_path):
    from controller.errors import ControllerError

    for text in ("", "[]", json.dumps({"jobs": [{"job": "x"}]}), json.dumps({"jobs": 3})):
        with pytest.raises(ControllerError, match="not a batch results file"):
            load_results(text, "b.json")


def test_a_batch_without_cache_runs_its_jobs_again(client, folder):
    """Each batch's tasks are its own: the same job right after is run, not handed the old result."""
    jobs = make_jobs(find_programs([str(folder / "good.prg")]), {}, SETTINGS)
    first, second = (run_batch(jobs, cache_dir=None, client=client).results[0] for _ in range(2))
    assert first.facts() == second.facts() and first.wall_time != second.wall_time


CALLER = """PROGRAM caller
  MOVJ P1 VJ=60% FINE
  CALL good
  WAIT 0.1s
END

POINTS
  P1 = JOINT(-20, 0, 0, 0, 30, 0)
"""


def test_a_called_programs_instruction_times_name_its_file(folder, tmp_path):
    """One job run in this process: the rows of good.prg (CALLed) are filed under it."""
    from controller.batch.adapter import run_job

    cell = tmp_path / "cell"
    cell.mkdir()
    (cell / "caller.prg").write_text(CALLER)
    (cell / "good.prg").write_text((folder / "good.prg").read_text())
    (job,) = make_jobs(find_programs([str(cell / "caller.prg")]), {}, SETTINGS)
    result = run_job(job)
    assert result.outcome == "done", result.message
    rows = {(r["file"], r["line"]): r["seconds"] for r in result.instructions}
    caller, good = f"{cell}/caller.prg", f"{cell}/good.prg"
    assert {f for f, _ in rows} == {caller, good}
    assert {ln for f, ln in rows if f == caller} == {2, 4}       # its MOVJ and its WAIT
    assert {ln for f, ln in rows if f == good} == {2, 3}         # good's two MOVJs, its own lines
    assert rows[(caller, 4)] == pytest.approx(0.1, abs=0.01)
    assert rows[(good, 2)] > 0.1 and rows[(good, 3)] > 0.1
    assert sum(rows.values()) == pytest.approx(result.cycle_time, abs=0.05)
