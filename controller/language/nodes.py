"""The syntax tree: every node carries the 1-based ``line`` and ``column`` where it starts.

Expressions evaluate to numbers or booleans; a :class:`Quantity` is an expression with the unit
written after it (``100mm/s``, ``(2*v)mm/s``). Statements are one line each, except the blocks
(IF, WHILE, FOR, LOOP), which hold their bodies and the position of their closing keyword.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union


@dataclass(eq=False)
class Node:
    line: int
    column: int


# --- expressions ---------------------------------------------------------------------------


@dataclass(eq=False)
class Number(Node):
    value: float
    unit: str | None = None


@dataclass(eq=False)
class Bool(Node):
    value: bool


@dataclass(eq=False)
class Name(Node):
    """A variable, or TIMEDOUT (the last WAIT ... TIMEOUT= ran out)."""

    name: str          # upper case
    text: str = ""     # as written


@dataclass(eq=False)
class Input(Node):
    """``DI[index]``: a digital input, a boolean."""

    index: "Expr"


@dataclass(eq=False)
class Unary(Node):
    op: str            # "-", "NOT"
    operand: "Expr"


@dataclass(eq=False)
class Binary(Node):
    op: str            # + - * / MOD = <> < > <= >= AND OR
    left: "Expr"
    right: "Expr"


@dataclass(eq=False)
class Function(Node):
    name: str          # upper case: ABS, SQRT, SIN, COS, ROUND, MIN, MAX
    args: list["Expr"]


Expr = Union[Number, Bool, Name, Input, Unary, Binary, Function]


@dataclass(eq=False)
class Quantity(Node):
    """A value with its written unit (``unit`` None when the program left it out)."""

    expr: Expr
    unit: str | None


# --- motion targets and options ------------------------------------------------------------


@dataclass(eq=False)
class PointRef(Node):
    name: str          # upper case
    text: str = ""


@dataclass(eq=False)
class Offset(Node):
    """``OFFS(P, dx, dy, dz)``: point P shifted by dx, dy, dz mm along the active FRAME's axes."""

    point: PointRef
    dx: Expr
    dy: Expr
    dz: Expr


Target = Union[PointRef, Offset]


@dataclass(eq=False)
class Option(Node):
    """``KEY=value`` after a motion (``V=100mm/s``), or the flag ``FINE`` (value None)."""

    key: str           # upper case: V, VJ, Z, ACC, MODE, FINE
    value: Quantity | Name | None


# --- statements ----------------------------------------------------------------------------


@dataclass(eq=False)
class Move(Node):
    kind: str          # MOVJ, MOVL, MOVC, MOVS
    targets: list[Target]
    options: list[Option]
    text: str = ""


@dataclass(eq=False)
class SetOutput(Node):
    index: Expr
    value: Expr


@dataclass(eq=False)
class WaitTime(Node):
    duration: Quantity


@dataclass(eq=False)
class WaitUntil(Node):
    condition: Expr
    timeout: Quantity | None
    text: str = ""


@dataclass(eq=False)
class Speed(Node):
    """``SPEED 50%``: scale the speeds of the moves that follow (program override)."""

    percent: Quantity


@dataclass(eq=False)
class Load(Node):
    """``LOAD(mass, cx, cy, cz)``: the payload at the flange from here on, mass in kg and its
    centre of gravity in mm in the flange frame (``LOAD(0, 0, 0, 0)``: no payload)."""

    mass: Expr
    cog: list[Expr]


@dataclass(eq=False)
class Supervision(Node):
    """``SUPERVISION(p)`` or ``SUPERVISION(p1, ..., p6)``: collision supervision's sensitivity
    [%] for every axis or per axis from here to the next SUPERVISION or the program's end (100
    the cabinet's default, lower more sensitive, 0 off; ABB ``MotionSup \\TuneValue``), and
    with ``RETRACT=5mm`` the retract after a collision stop in that section (None: the
    cabinet's setting; 0 off)."""

    percent: list[Expr]
    retract: Quantity | None = None


@dataclass(eq=False)
class SelectTool(Node):
    name: str          # upper case; TOOL0 is the robot file's tool
    text: str = ""


@dataclass(eq=False)
class SelectFrame(Node):
    name: str          # upper case; WORLD is the world frame
    text: str = ""


@dataclass(eq=False)
class VarDecl(Node):
    name: str
    value: Expr
    text: str = ""


@dataclass(eq=False)
class Assign(Node):
    name: str
    value: Expr
    text: str = ""


@dataclass(eq=False)
class If(Node):
    condition: Expr
    then: list["Statement"]
    orelse: list["Statement"]
    else_line: int | None = None
    end_line: int = 0


@dataclass(eq=False)
class While(Node):
    condition: Expr
    body: list["Statement"]
    end_line: int = 0


@dataclass(eq=False)
class For(Node):
    var: str
    start: Expr
    stop: Expr
    step: Expr | None
    body: list["Statement"]
    text: str = ""
    end_line: int = 0


@dataclass(eq=False)
class Loop(Node):
    """``LOOP n ... ENDLOOP`` repeats n times; ``LOOP ... ENDLOOP`` repeats until stopped."""

    count: Expr | None
    body: list["Statement"]
    end_line: int = 0


@dataclass(eq=False)
class Call(Node):
    name: str          # upper case
    text: str = ""


Statement = Union[Move, SetOutput, WaitTime, WaitUntil, Speed, SelectTool, SelectFrame, VarDecl,
                  Assign, If, While, For, Loop, Call]
BLOCKS = (If, While, For, Loop)


# --- point table ---------------------------------------------------------------------------


@dataclass(eq=False)
class PointDef(Node):
    """One line of the POINTS table.

    ``kind`` is "POINT" (``CART(...)`` and/or ``JOINT(...)``, optional ``CONF=``), "TOOL" or
    "FRAME" (``TOOL(x, y, z, rx, ry, rz)``: a flange-to-TCP transform, ``FRAME(...)``: a user
    frame in world coordinates). Values as written: mm and degrees.
    """

    name: str          # upper case
    text: str
    kind: str
    cart: list[float] | None = None
    joint: list[float] | None = None
    conf: str | None = None
    cart_pos: tuple[int, int] = (0, 0)
    joint_pos: tuple[int, int] = (0, 0)
    conf_pos: tuple[int, int] = (0, 0)


@dataclass(eq=False)
class Program(Node):
    """A parsed program file: its instructions, its point table and the text it came from.

    ``source`` is the exact text parsed; :func:`controller.language.files.save` writes it back
    unchanged, so comments and formatting survive. ``lines`` are its lines without breaks.
    """

    name: str          # upper case, as after PROGRAM
    text: str          # as written after PROGRAM
    file: str
    body: list[Statement]
    points: dict[str, PointDef]
    source: str
    lines: list[str]
    end_line: int = 0
    points_line: int | None = None
    point_lines: list[int] = field(default_factory=list)
    syntax_errors: list = field(default_factory=list)
    robot: tuple[str, int, int] | None = None   # ROBOT header: name as written, line, column
