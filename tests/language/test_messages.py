"""The messages people see for typical mistakes, word for word (file:line:col: message)."""

import pytest

from controller.errors import ProgramError, ProgramErrors
from controller.language import check_text, parse

J0 = "  P1 = JOINT(0, 0, 0, 0, 30, 0)\n"
POINTS = "END\nPOINTS\n" + J0

CASES = [
    ("misspelled instruction", "PROGRAM t\n  MOVEL P1 V=100mm/s\n" + POINTS,
     ["t.prg:2:3: unknown instruction 'MOVEL': did you mean MOVL?"]),
    ("undefined point", "PROGRAM t\n  MOVL P7 V=100mm/s\nEND\n",
     ["t.prg:2:8: undefined point 'P7': define it in the POINTS table, as in "
      "P7 = CART(x, y, z, rx, ry, rz)"]),
    ("missing unit", "PROGRAM t\n  MOVL P1 V=100\n" + POINTS,
     ["t.prg:2:13: V= needs a unit: write V=100mm/s"]),
    ("wrong unit", "PROGRAM t\n  MOVL P1 V=100%\n" + POINTS,
     ["t.prg:2:13: V= takes a speed in mm/s, not %"]),
    ("foreign unit", "PROGRAM t\n  MOVL P1 V=0.1m/s\n" + POINTS,
     ["t.prg:2:13: V= takes a speed in mm/s, not m/s"]),
    ("unknown unit", "PROGRAM t\n  WAIT 2sec\nEND\n",
     ["t.prg:2:9: unknown unit 'sec' after 2: units are mm/s, mm, %, s and ms"]),
    ("unit in capitals", "PROGRAM t\n  WAIT 2S\nEND\n",
     ["t.prg:2:9: unknown unit 'S' after 2: write it in lower case: s"]),
    ("joint speed on a line", "PROGRAM t\n  MOVL P1 VJ=20%\n" + POINTS,
     ["t.prg:2:11: MOVL takes its speed as V= in mm/s, not VJ=: write V=100mm/s"]),
    ("line speed on a joint move", "PROGRAM t\n  MOVJ P1 V=100mm/s\n" + POINTS,
     ["t.prg:2:11: MOVJ takes its speed as VJ= (percent of the joints' top speed), not V=: "
      "write VJ=20%"]),
    ("no speed", "PROGRAM t\n  MOVL P1 Z=5mm\n" + POINTS,
     ["t.prg:2:3: MOVL needs a speed: add V= in mm/s, as in V=100mm/s"]),
    ("unterminated IF", "PROGRAM t\n  IF DI[1]=ON THEN\n    SET DO[1]=ON\nEND\n",
     ["t.prg:2:3: IF without ENDIF: add ENDIF to close the IF opened at line 2"]),
    ("unterminated WHILE", "PROGRAM t\n  VAR n = 0\n  WHILE n < 3\n    n = n + 1\nEND\n",
     ["t.prg:3:3: WHILE without ENDWHILE: add ENDWHILE to close the WHILE opened at line 3"]),
    ("no END", "PROGRAM t\n  WAIT 1s\n",
     ["t.prg:1:1: PROGRAM t has no END: add END after the last instruction"]),
    ("stray ENDIF", "PROGRAM t\n  WAIT 1s\n  ENDIF\nEND\n",
     ["t.prg:3:3: ENDIF without a matching IF"]),
    ("unreachable point", "PROGRAM t\n  MOVL FAR V=100mm/s\nEND\nPOINTS\n"
     "  FAR = CART(1500, 0, 500, 0, 0, 0)\n",
     ["t.prg:2:8: point FAR is out of reach: no joint solution within the limits for "
      "x, y, z = 1500.0, 0.0, 500.0 mm"]),
    ("CALL to a missing program", "PROGRAM t\n  CALL nosuch\nEND\n",
     ["t.prg:2:8: CALL nosuch: no program nosuch.prg in {folder}"]),
    ("undefined variable", "PROGRAM t\n  count = count + 1\nEND\n",
     ["t.prg:2:3: undefined variable 'count': declare it first with VAR count = 0"]),
    ("joint limit", "PROGRAM t\n  MOVJ P1 VJ=10%\nEND\nPOINTS\n  P1 = JOINT(0, 95, 0, 0, 30, 0)\n",
     ["t.prg:5:8: P1: J2 = 95 deg is outside its limits -130 .. 80 deg"]),
    ("JOINT and CART disagree (Table 2's P2 misprint)", "PROGRAM t\n  MOVL P2 V=100mm/s\nEND\n"
     "POINTS\n  P2 = CART(420, 61.74, 750.4, 0, 11.25, -11.25) "
     "JOINT(-171, 26.75, 127.2, 4.79, 36, -112.7)\n",
     ["t.prg:2:8: point P2: its JOINT values put the TCP 3.2 mm and 0.53 deg away from its CART "
      "values: teach it again, or delete the wrong one of the two"]),
    ("output out of range", "PROGRAM t\n  SET DO[17]=ON\nEND\n",
     ["t.prg:2:10: DO[17] does not exist: the cell has DO[1] to DO[16]"]),
    ("WAIT for a number", "PROGRAM t\n  VAR n = 1\n  WAIT n\nEND\n",
     ["t.prg:3:8: WAIT needs a condition such as DI[1]=ON, or a time with its unit such as "
      "WAIT 0.5s"]),
    ("CART with 5 values", "PROGRAM t\n  WAIT 1s\nEND\nPOINTS\n  P1 = CART(420, 0, 715, 0, 0)\n",
     ["t.prg:5:12: CART needs 6 values (x, y, z, rx, ry, rz in mm and degrees), got 5"]),
    ("point defined twice", "PROGRAM t\n  WAIT 1s\n" + POINTS + "  P1 = JOINT(0, 0, 0, 0, 40, 0)\n",
     ["t.prg:6:3: point P1 is defined twice (first at line 5)"]),
    ("unreachable code", "PROGRAM t\n  LOOP\n    WAIT 1s\n  ENDLOOP\n  SET DO[1]=ON\nEND\n",
     ["t.prg:5:3: unreachable instruction: the LOOP at line 2 repeats for ever"]),
    ("FINE and a zone", "PROGRAM t\n  MOVL P1 V=100mm/s Z=5mm FINE\n" + POINTS,
     ["t.prg:2:21: Z= and FINE contradict each other: FINE stops exactly at the point, Z= "
      "blends past it; keep one"]),
    ("a number as condition", "PROGRAM t\n  IF 3 THEN\n  ENDIF\nEND\n",
     ["t.prg:2:6: expected a condition, found a number"]),
    ("missing THEN", "PROGRAM t\n  IF DI[1]=ON\n  ENDIF\nEND\n",
     ["t.prg:2:14: expected THEN at the end of the IF line, found the end of the line"]),
    ("program name and file name differ", "PROGRAM other\n  WAIT 1s\nEND\n",
     ["t.prg:1:1: PROGRAM other does not match the file name t.prg: CALL finds a program by "
      "its file, so name it PROGRAM t"]),
    ("configuration that cannot reach", "PROGRAM t\n  MOVL P1 V=100mm/s\nEND\nPOINTS\n"
     "  P1 = CART(420, -61.74, 679.6, 0, 33.78, -33.81) CONF=FDN\n",
     ["t.prg:2:8: point P1 cannot be reached in CONF=FDN (front down noflip); it can in "
      "CONF=BUF, BUN, FUF, FUN"]),
    ("CONF that contradicts the JOINT values", "PROGRAM t\n  MOVL P1 V=100mm/s\nEND\nPOINTS\n"
     "  P1 = CART(420, 100, 715, 0, 0, 0) CONF=FUF JOINT(-166.61, 29.83, 129.9, 0, 20.27, -103.39)\n",
     ["t.prg:2:8: point P1: CONF=FUF but its JOINT values are in CONF=BUF (back up flip): correct "
      "CONF= or teach it again"]),
    ("'#' comment", "PROGRAM t\n  WAIT 1s # one second\nEND\n",
     ["t.prg:2:11: unexpected '#': comments start with ';'"]),
    ("override above 100 %", "PROGRAM t\n  SPEED 150%\nEND\n",
     ["t.prg:2:9: SPEED is a percentage above 0% and at most 100%, got 150%"]),
    ("MOVC with one point", "PROGRAM t\n  MOVC P1 V=100mm/s\n" + POINTS,
     ["t.prg:2:3: MOVC takes 2 points, got 1: write MOVC VIA END (a via point and an end point)"]),
    ("a spline through the same point twice", "PROGRAM t\n  MOVS P1 P1 V=100mm/s\n" + POINTS,
     ["t.prg:2:11: MOVS goes from P1 to P1: neighbouring points of a spline must differ"]),
    ("an arc whose via point is its end", "PROGRAM t\n  MOVC P1 P1 V=100mm/s\n" + POINTS,
     ["t.prg:2:11: MOVC's via point and end point are both P1: an arc needs three distinct "
      "points"]),
    ("an unknown MOVS mode", "PROGRAM t\n  MOVS P1 P2 V=100mm/s MODE=FAST\n" + POINTS
     + "  P2 = JOINT(10, 0, 0, 0, 30, 0)\n",
     ["t.prg:2:29: MODE= is THROUGH (the spline passes through the points) or CONTROL (the "
      "points are its control vertices)"]),
    ("undefined tool", "PROGRAM t\n  TOOL GRIP\nEND\n",
     ["t.prg:2:8: undefined tool 'GRIP': define it in the POINTS table, as in "
      "GRIP = TOOL(x, y, z, rx, ry, rz), add it to the cell's tools in {folder}/tools.yaml "
      "(none yet), or use TOOL0"]),
    ("unit inside an expression", "PROGRAM t\n  MOVL P1 V=2*50mm/s\n" + POINTS,
     ["t.prg:2:13: write the unit once, after the whole value, as in V=(2*50)mm/s"]),
    ("POINTS before END", "PROGRAM t\n  WAIT 1s\nPOINTS\n" + J0,
     ["t.prg:3:1: POINTS before END: close the program with END before the POINTS table"]),
    ("missing PROGRAM", "MOVL P1 V=100mm/s\n" + POINTS,
     ["t.prg:1:1: a program starts with PROGRAM <name>, found 'MOVL'"]),
]


@pytest.mark.parametrize("source, expected", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_message_word_for_word(source, expected, robot, folder):
    _, errors = check_text(source, "t.prg", robot, folder.lib)
    assert [f"{e.location}: {e.message}" for e in errors] == \
        [m.format(folder=folder.path) for m in expected]


def test_error_prints_the_line_with_a_caret():
    with pytest.raises(ProgramError) as info:
        parse("PROGRAM t\n  MOVEL P1 V=100mm/s\nEND\n", "t.prg")
    assert str(info.value) == ("t.prg:2:3: unknown instruction 'MOVEL': did you mean MOVL?\n"
                               "      MOVEL P1 V=100mm/s\n"
                               "      ^")


def test_all_errors_of_a_file_come_together(robot):
    source = "PROGRAM t\n  MOVEL P1\n  WAIT 2\n  SET DO[0]=ON\n  MOVJ NOWHERE VJ=10%\nEND\n"
    with pytest.raises(ProgramErrors) as info:
        parse(source, "t.prg")
    assert [e.line for e in info.value.errors] == [2]      # the parser's own
    _, errors = check_text(source, "t.prg", robot)
    assert [(e.line, e.column) for e in errors] == [(2, 3), (3, 8), (4, 10), (5, 8)]
    combined = ProgramErrors(errors)
    assert str(combined).count("t.prg:") == 4
    assert (combined.file, combined.line, combined.column) == ("t.prg", 2, 3)
