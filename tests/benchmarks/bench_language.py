"""Benchmark: parse + check time of a 10,000-line robot program (target: at most 1 s).

Prints one JSON object. The program is generated (seeded): a point table of taught points
(FK of random joints within the limits, half with JOINT rows, half Cartesian only, so the
checker runs both the FK agreement test and the IK reachability test) and a body of moves,
I/O, waits, variables, expressions, IF/WHILE/FOR/LOOP blocks, TOOL and FRAME.

Figures (best of several repeats, this machine, this run):

- ``parse_s``: lexer + parser (``parse_program``);
- ``check_s``: the checker with the SR4C model (names, types, units, limits, reachability);
- ``parse_check_s``: both, the figure the target is about;
- the peer, lark (LALR, its fastest mode) parsing the same text into a tree with an
  equivalent grammar of the constructs used: syntax only, no positions in messages, no checks.

Run: ``.venv/bin/python tests/benchmarks/bench_language.py [--lines 10000]``.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import json

import numpy as np
from timing import best_time  # this folder is on sys.path when a script runs

from controller.language import check_program, parse_program
from controller.language.points import matrix_to_cart
from controller.robot import load_robot

LARK_GRAMMAR = r"""
start: _NL* "PROGRAM"i NAME _NL body "END"i _NL+ ("POINTS"i _NL point*)?
body: (stmt _NL+)*
?stmt: move | set | wait | speed | select | var | assign | if_ | while_ | for_ | loop
move: MOTION target+ option*
MOTION.2: /MOV[JLCS]/i
target: NAME | "OFFS"i "(" NAME "," expr "," expr "," expr ")"
option: "FINE"i | NAME "=" quantity
quantity: expr UNIT?
set: "SET"i "DO"i "[" expr "]" "=" expr
wait: "WAIT"i expr UNIT -> wait_time
    | "WAIT"i expr ("TIMEOUT"i "=" quantity)? -> wait_until
speed: "SPEED"i quantity
select: ("TOOL"i | "FRAME"i) NAME
var: "VAR"i NAME "=" expr
assign: NAME "=" expr
if_: "IF"i expr "THEN"i _NL+ body ("ELSE"i _NL+ body)? "ENDIF"i
while_: "WHILE"i expr _NL+ body "ENDWHILE"i
for_: "FOR"i NAME "=" expr "TO"i expr ("STEP"i expr)? _NL+ body "ENDFOR"i
loop: "LOOP"i expr? _NL+ body "ENDLOOP"i
?expr: or_
?or_: and_ ("OR"i and_)*
?and_: not_ ("AND"i not_)*
?not_: "NOT"i not_ | cmp
?cmp: sum (CMP sum)?
?sum: prod (ADD prod)*
?prod: unary (MUL unary)*
?unary: "-" unary | atom
?atom: NUMBER | "DI"i "[" expr "]" | NAME | "(" expr ")"
point: NAME "=" pvalue+ _NL+
pvalue: ("CART"i | "JOINT"i | "TOOL"i | "FRAME"i) "(" num ("," num)* ")" | "CONF"i "=" NAME
num: "-"? NUMBER
CMP: "<>" | "<=" | ">=" | "=" | "<" | ">"
ADD: "+" | "-"
MUL: "*" | "/"
UNIT.3: "mm/s" | "mm" | "ms" | "s" | "%"
NAME: /(?!(END|ENDIF|ELSE|ENDWHILE|ENDFOR|ENDLOOP|POINTS)\b)[A-Za-z_][A-Za-z0-9_]*/i
NUMBER: /\d+(\.\d*)?/
COMMENT: /;[^\n]*/
_NL: /(\r?\n)+/
%ignore /[ \t]+/
%ignore COMMENT
"""


def generate(n_lines: int, seed: int = 7) -> str:
    """A program of about ``n_lines`` lines (a tenth of them the point table)."""
    rng = np.random.default_rng(seed)
    robot = load_robot("sr4c")
    n_points = max(10, n_lines // 10)
    lo, hi = robot.limits.lower, robot.limits.upper
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    q = mid + rng.uniform(-0.6, 0.6, (n_points, 6)) * half
    q[:, 4] = rng.uniform(np.radians(10), np.radians(80), n_points)   # away from the wrist singularity
    T = robot.fk(q)
    table = []
    for i in range(n_points):
        cart = ", ".join(f"{v:.3f}" for v in matrix_to_cart(T[i]))
        joint = ", ".join(f"{v:.4f}" for v in np.degrees(q[i]))
        table.append(f"  P{i} = CART({cart})" + (f" JOINT({joint})" if i % 2 == 0 else ""))
    table.append("  GRIP = TOOL(0, 0, 0, 0, 0, 0)")
    table.append("  BASE = FRAME(0, 0, 0, 0, 0, 0)")
    body = ["  VAR n = 0", "  VAR k = 3", "  TOOL GRIP", "  FRAME BASE", "  SPEED 80%"]
    def pick(k: int = 1) -> str:
        """``k`` distinct point names (a spline or an arc needs distinct neighbours)."""
        return " ".join(f"P{i}" for i in rng.choice(n_points, size=k, replace=False))

    while len(body) + len(table) + 4 < n_lines:
        r = rng.integers(8)
        if r == 0:
            body += ["  FOR i = 1 TO k STEP 1", f"    MOVL {pick()} V=(50 + i * 10)mm/s Z=5mm",
                     f"    MOVJ {pick()} VJ=30% FINE  ; joint move", "  ENDFOR"]
        elif r == 1:
            body += ["  IF DI[2]=ON AND n < 10 THEN", "    SET DO[3]=ON", "  ELSE",
                     "    WAIT DI[4]=ON TIMEOUT=2s", "  ENDIF"]
        elif r == 2:
            body += ["  WHILE n < 5", "    n = n + 1", f"    MOVL OFFS({pick()}, 0, 0, 0) V=100mm/s",
                     "  ENDWHILE", "  n = 0"]
        elif r == 3:
            body += ["  LOOP 2", f"    MOVC {pick(2)} V=150mm/s Z=10mm", "  ENDLOOP"]
        elif r == 4:
            body.append(f"  MOVS {pick(4)} V=200mm/s FINE")
        elif r == 5:
            body += ["  WAIT 0.2s", "  SET DO[1]=OFF"]
        else:
            body.append(f"  MOVL {pick()} V=250mm/s Z=2mm ACC=80%")
    return "\n".join(["; generated benchmark program", "PROGRAM bench", *body, "END", "POINTS",
                      *table]) + "\n"



def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lines", type=int, default=10_000)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    robot = load_robot("sr4c")
    text = generate(args.lines)
    n_lines = text.count("\n")
    program, errors = parse_program(text, "bench.prg")
    check_errors = check_program(program, robot)
    if errors or check_errors:
        raise SystemExit(f"generated program has errors: {(errors + check_errors)[0]}")
    parse_s = best_time(lambda: parse_program(text, "bench.prg"), args.repeats)
    check_s = best_time(lambda: check_program(program, robot), args.repeats)
    both_s = best_time(lambda: check_program(parse_program(text, "bench.prg")[0], robot),
                       args.repeats)

    peer: dict = {"name": "lark (LALR), syntax tree only, same text"}
    try:
        import lark
        parser = lark.Lark(LARK_GRAMMAR, parser="lalr", maybe_placeholders=False)
        parser.parse(text)
        peer.update(version=importlib.metadata.version("lark"),
                    parse_s=round(best_time(lambda: parser.parse(text), args.repeats), 4))
    except ImportError:
        peer["error"] = "lark is not installed (pip install -e '.[bench]')"

    print(json.dumps({
        "benchmark": "language parse + check",
        "lines": n_lines,
        "statements_top_level": len(program.body),
        "points": len(program.points),
        "parse_s": round(parse_s, 4),
        "check_s": round(check_s, 4),
        "parse_check_s": round(both_s, 4),
        "lines_per_s": round(n_lines / both_s),
        "target_s": 1.0,
        "meets_target": both_s <= 1.0,
        "peer": peer,
    }))


if __name__ == "__main__":
    main()
