"""A demo program per vendor family runs on its arm in lockstep to done within 0.1 mm of its
path; its ROBOT header makes the checker refuse it on another arm."""

from pathlib import Path

import pytest

from controller.cli import main
from controller.errors import ProgramErrors
from controller.language.files import check_text, load
from controller.robot import load_robot

DEMOS = Path(__file__).resolve().parents[2] / "programs" / "demos"
FAMILIES = {"kuka": "kr6_r700", "abb": "irb120", "fanuc": "lrmate200id7l", "yaskawa": "gp8",
            "staubli": "tx2_60", "ur": "ur5e"}


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_the_demo_runs_on_its_arm_in_lockstep_to_done(family, capsys):
    code = main(["run", str(DEMOS / f"demo_{family}.prg"), "--robot", FAMILIES[family]])
    out = capsys.readouterr().out
    assert code == 0, out
    assert f"demo_{family}: done" in out and "alarms           none" in out
    deviation = float(out.split("path deviation")[1].split(":")[1].split("mm")[0])
    end = float(out.split("end point")[1].split("mm")[0])
    assert deviation < 0.1 and end < 0.1


def test_a_program_taught_on_another_robot_is_refused_at_its_robot_line(capsys):
    path = DEMOS / "demo_kuka.prg"
    with pytest.raises(ProgramErrors) as info:
        load(path, load_robot("gp8"))
    first = info.value.errors[0]
    assert (first.line, first.column) == (6, 7)
    assert first.message.startswith("this program was taught on kr6_r700, but the controller's robot "
                                    "is gp8 (GP8): run it with --robot kr6_r700")
    assert main(["check", str(path), "--robot", "gp8"]) == 1
    assert "demo_kuka.prg:6:7: this program was taught on kr6_r700" in capsys.readouterr().err
    assert main(["run", str(path), "--robot", "gp8"]) != 0     # nothing moves
    capsys.readouterr()


def test_the_robot_line_takes_the_file_name_or_the_robots_name():
    text = "ROBOT {}\nPROGRAM p\n  MOVJ H VJ=10% FINE\nEND\nPOINTS\n  H = JOINT(0, -90, 90, 0, 90, 0)\n"
    kuka = load_robot("kr6_r700")
    for name in ("kr6_r700", "KR6_R700", "kr_6_r700_sixx"):
        program, errors = check_text(text.format(name), "p.prg", kuka)
        assert errors == [] and program.robot[0] == name
    _, errors = check_text("; no header\n" + text.split("\n", 1)[1], "p.prg", kuka)
    assert errors == []                                         # the header is optional


@pytest.mark.parametrize("line, message", [
    ("ROBOT", "the robot's name after ROBOT"),
    ("ROBOT kr6_r700 extra", "extra"),
    ("ROBOT 12", "the robot's name after ROBOT"),
])
def test_a_bad_robot_line_is_a_syntax_error_saying_where(line, message):
    text = f"{line}\nPROGRAM p\nEND\n"
    _, errors = check_text(text, "p.prg", load_robot("kr6_r700"))
    assert errors and errors[0].line == 1 and message in str(errors[0])
