"""Where the motion at a program line goes, for "move to point" from the editor.

Vendor pendants move to the target of any motion instruction under the cursor, inside loops and
branches too. Its target there may depend on what the program computed on the way (a loop's
counter in an ``OFFS``), so the program is run dry from its start: every instruction executes
as in a run, motions are not made, a WAIT is taken as satisfied at once (by the first input
pattern that satisfies it) and the inputs are otherwise the cell's present ones. The first time
that run reaches the line, its motion is the answer: the values the program would have there.
A line the dry run never reaches (a branch not taken with these inputs) moves to its point as
taught, under the TOOL and FRAME written above it; a target that only the program's values
define (``OFFS`` of a point there) is refused, naming the point to move to instead.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controller.errors import ProgramError
from controller.language import nodes as n
from controller.language.actions import N_INPUTS, IOState, Motion, WaitInput
from controller.language.interpreter import Interpreter
from controller.language.points import cart_to_matrix
from controller.planner.requests import CartesianTarget, JointTarget, MoveJ, MotionRequest, SourceRef
from controller.teach.touchup import motion_at, named_transform, touch_up_target

#: The most actions a dry run takes looking for a line (a WHILE TRUE cell loop that never
#: passes it ends here): linear in this bound, a few milliseconds for the shipped programs.
DRY_RUN_ACTIONS = 20_000


@dataclass(frozen=True)
class LineMotion:
    """The motion at a line and how its values were found.

    request : the planner request (world coordinates, its TOOL in ``request.tool``).
    how : ``"run"`` (the program's values the first time a run from the start gets there) or
        ``"taught"`` (the point as taught: the dry run never reached the line).
    """

    request: MotionRequest
    how: str


def motion_for_line(program: n.Program, robot, library, line: int,
                    inputs: tuple[bool, ...] = (False,) * N_INPUTS) -> LineMotion:
    """The motion request the instruction at ``line`` (1-based, inside blocks too) makes.

    Raises :class:`ProgramError` at the line when it is no motion, or when the dry run never
    reaches it and its target is an ``OFFS`` (defined only by the program's values).
    """
    move = motion_at(program, line)
    if move is None:
        raise ProgramError(f"line {line} is no motion instruction: put the cursor on a MOVJ, "
                           "MOVL, MOVC or MOVS", program.file, line, 1, _text(program, line))
    found = _dry_run_to(program, robot, library, line, inputs)
    if found is not None:
        return LineMotion(found.request, "run")
    return LineMotion(_as_taught(program, move, robot, library, line), "taught")


def _dry_run_to(program: n.Program, robot, library, line: int, inputs: tuple[bool, ...]) -> Motion | None:
    interp = Interpreter(program, robot, library)
    present = list(inputs)[:N_INPUTS] + [False] * max(0, N_INPUTS - len(inputs))
    io = IOState(inputs=tuple(present), timed_out=False)
    for _ in range(DRY_RUN_ACTIONS):
        action = interp.next(io)
        if action is None:
            return None
        if isinstance(action, Motion) and action.source.line == line and action.source.file == program.file:
            return action
        if isinstance(action, WaitInput):
            present = _satisfying(action, present)
        io = IOState(inputs=tuple(present), timed_out=False)
    return None


def _satisfying(wait: WaitInput, inputs: list[bool]) -> list[bool]:
    """``inputs`` changed as little as the WAIT needs to go on (its first satisfying pattern)."""
    condition = wait.condition
    if condition(inputs):
        return inputs
    for bits in sorted(getattr(condition, "holds", ())):
        candidate = list(inputs)
        for k, index in enumerate(condition.indices):
            candidate[index - 1] = bool(bits >> k & 1)
        if condition(candidate):
            return candidate
    return inputs            # a condition no input satisfies: the WAIT would time out, as in a run


def _as_taught(program: n.Program, move: n.Move, robot, library, line: int) -> MoveJ:
    offset = next((t for t in move.targets if isinstance(t, n.Offset)), None)
    if offset is not None:
        raise ProgramError(f"a run from the start with the inputs as they are never reaches line {line}, "
                           f"and its target OFFS({offset.point.text}, ...) takes the values the program "
                           f"has there: move to a line that goes to {offset.point.text}, or run to line {line}",
                           program.file, line, offset.column, _text(program, line))
    target = touch_up_target(program, line, None if len(move.targets) == 1 else move.targets[-1].column)
    pdef = program.points[target.point.upper()]
    tool = named_transform(program, target.tool, "TOOL", library)
    source = SourceRef(program.file, line, move.column, _text(program, line).split(";")[0].strip())
    if pdef.joint is not None:
        goal = JointTarget(q=np.radians(pdef.joint), name=pdef.text)
    else:
        world2frame = named_transform(program, target.frame, "FRAME", library)
        frame2tcp = cart_to_matrix(pdef.cart)
        world2tcp = frame2tcp if world2frame is None else world2frame @ frame2tcp
        goal = CartesianTarget(pose=world2tcp, name=pdef.text, q_hint=None, config=pdef.conf)
    return MoveJ(target=goal, tool=tool, source=source)


def _text(program: n.Program, line: int) -> str:
    return program.lines[line - 1] if 1 <= line <= len(program.lines) else ""
