"""Programs using the cell's named tools and frames: ``TOOL gripper``, ``FRAME table``."""

import numpy as np
import pytest

from controller.cli import main
from controller.language import Interpreter, ProgramLibrary, check_text
from controller.language.actions import Motion
from controller.language.interpreter import dry_run
from controller.language.points import matrix_to_cart
from controller.planner import Planner
from controller.robot import load_robot
from controller.teach.table import load_table

TABLE = """\
tools:
  gripper: [0, 0, 120, 0, 0, 0]
  welder: [30, 0, 250, 0, 20, 0]
frames:
  table: [450, -100, 200, 0, 0, 30]
"""
Q_A = np.radians([10, 10, 10, 0, 60, 0])
Q_B = np.radians([-15, 20, 5, 10, 50, -10])


@pytest.fixture(scope="module")
def robot():
    return load_robot("sr4c")


def cart_text(robot, q, tool, world2frame):
    frame2tcp = np.linalg.inv(world2frame) @ robot.fk(q, tool=tool)
    return "CART(" + ", ".join(f"{v:.4f}" for v in matrix_to_cart(frame2tcp)) + ")"


@pytest.fixture
def cell(tmp_path, robot):
    """A programs folder with tools.yaml and a program moving in FRAME table with TOOL gripper."""
    (tmp_path / "tools.yaml").write_text(TABLE)
    table = load_table(tmp_path / "tools.yaml")
    tool, frame = table.transform("TOOL", "gripper"), table.transform("FRAME", "table")
    (tmp_path / "named.prg").write_text(
        "PROGRAM named\n"
        "  MOVJ HOME VJ=50% FINE\n"
        "  TOOL gripper\n"
        "  FRAME Table\n"
        "  MOVJ A VJ=50% FINE\n"
        "  MOVL B V=200mm/s FINE\n"
        "  MOVL OFFS(B, 0, 0, 20) V=200mm/s FINE\n"
        "END\n"
        "POINTS\n"
        "  HOME = JOINT(0, 0, 0, 0, 30, 0)\n"
        f"  A = {cart_text(robot, Q_A, tool, frame)}\n"
        f"  B = {cart_text(robot, Q_B, tool, frame)}\n")
    return tmp_path, tool, frame


def test_a_program_using_named_tools_and_frames_checks_clean(cell, robot):
    folder, _, _ = cell
    library = ProgramLibrary(folder, robot)
    program = library.load("named")          # raises ProgramErrors on any error
    assert program.name == "NAMED"


def test_the_interpreter_applies_the_named_tool_and_frame(cell, robot):
    folder, tool, frame = cell
    library = ProgramLibrary(folder, robot)
    interp = Interpreter(library.load("named"), robot, library)
    moves = [a.request for a in dry_run(interp) if isinstance(a, Motion)]
    assert moves[0].tool is None
    np.testing.assert_allclose(moves[1].tool, tool)
    np.testing.assert_allclose(interp.world2frame, frame)
    # B's CART is in the frame: the request is the world pose of the gripper's TCP at Q_B
    np.testing.assert_allclose(moves[2].target.pose, robot.fk(Q_B, tool=tool), atol=1e-6)
    # OFFS shifts along the frame's z, which is the world's z here (the frame turns about z)
    np.testing.assert_allclose(moves[3].target.pose[:3, 3] - moves[2].target.pose[:3, 3],
                               [0, 0, 0.020], atol=1e-9)


def test_the_planner_plans_it_with_the_named_tool(cell, robot):
    folder, tool, _ = cell
    library = ProgramLibrary(folder, robot)
    requests = [a.request for a in dry_run(Interpreter(library.load("named"), robot, library))
                if isinstance(a, Motion)]
    traj = Planner(robot).plan(requests, robot.home)
    lines = np.array([traj.sources[m].line for m in traj.move])
    end_b = np.flatnonzero(lines == 6)[-1]
    np.testing.assert_allclose(robot.fk(traj.q[end_b], tool=tool)[:3, 3],
                               robot.fk(Q_B, tool=tool)[:3, 3], atol=1e-5)
    # the MOVL keeps the gripper's TCP (not the flange) on the straight line
    on_line = robot.fk(traj.q[lines == 6], tool=tool)[:, :3, 3]
    start, end = on_line[0], on_line[-1]
    d = np.linalg.norm(np.cross(on_line - start, end - start), axis=1) / np.linalg.norm(end - start)
    assert d.max() < 1e-4


def test_controller_plan_plans_it(cell, capsys):
    folder, _, _ = cell
    out = folder / "traj.txt"
    assert main(["plan", str(folder / "named.prg"), "--out", str(out)]) == 0
    assert "4 motions planned" in capsys.readouterr().out
    assert set(np.unique(np.loadtxt(out)[:, -1])) <= {2, 5, 6, 7}


def errors(folder, robot, text):
    _, errs = check_text(text, str(folder / "t.prg"), robot, ProgramLibrary(folder, robot))
    return [f"{e.line}:{e.column}: {e.message}" for e in errs]


def test_an_unknown_name_says_which_names_exist_and_how_to_add_one(cell, robot):
    folder, _, _ = cell
    assert errors(folder, robot, "PROGRAM t\n  TOOL grippr\n  FRAME desk\nEND\n") == [
        "2:8: undefined tool 'grippr': did you mean gripper? the cell's tools are gripper, "
        "welder; define it in the POINTS table, as in grippr = TOOL(x, y, z, rx, ry, rz), add it "
        f"to the cell's tools in {folder}/tools.yaml, or use TOOL0",
        "3:9: undefined frame 'desk': the cell's frames are table; define it in the POINTS "
        "table, as in desk = FRAME(x, y, z, rx, ry, rz), add it to the cell's frames in "
        f"{folder}/tools.yaml, or use WORLD"]


def test_a_tool_name_is_no_frame(cell, robot):
    folder, _, _ = cell
    [err] = errors(folder, robot, "PROGRAM t\n  FRAME gripper\nEND\n")
    assert err.startswith("2:9: undefined frame 'gripper': the cell's frames are table")


def test_a_broken_table_is_named_in_the_error(cell, robot):
    folder, _, _ = cell
    (folder / "tools.yaml").write_text("tools:\n  gripper: [0, 0, 120]\n")
    [err] = errors(folder, robot, "PROGRAM t\n  TOOL gripper\nEND\n")
    assert f"tools.yaml has 1 error (first: {folder}/tools.yaml:2:12: tool gripper needs six " \
           "values, got 3" in err


def test_the_programs_own_entry_comes_first(cell, robot):
    folder, _, _ = cell
    text = ("PROGRAM t\n  TOOL gripper\n  MOVJ P VJ=10%\nEND\nPOINTS\n"
            "  gripper = TOOL(0, 0, 5, 0, 0, 0)\n  P = JOINT(0, 0, 0, 0, 30, 0)\n")
    (folder / "t.prg").write_text(text)
    library = ProgramLibrary(folder, robot)
    interp = Interpreter(library.load("t"), robot, library)
    [move] = [a.request for a in dry_run(interp) if isinstance(a, Motion)]
    np.testing.assert_allclose(move.tool[:3, 3], [0, 0, 0.005])


def test_the_checker_tests_reach_with_the_named_tool(cell, robot):
    folder, tool, _ = cell
    far = robot.fk(np.radians([0, 45, -45, 0, 0, 0]))   # close to the base: a 250 mm welder
                                                        # held there cannot be reached
    cart = ", ".join(f"{v:.3f}" for v in matrix_to_cart(far))
    text = (f"PROGRAM t\n  MOVL P V=100mm/s\n  TOOL welder\n  MOVL P V=100mm/s\nEND\nPOINTS\n"
            f"  P = CART({cart})\n")
    errs = errors(folder, robot, text)
    assert len(errs) == 1 and errs[0].startswith("4:8: point P is out of reach with TOOL WELDER")


def test_an_edited_table_is_read_again(cell, robot):
    folder, _, _ = cell
    library = ProgramLibrary(folder, robot)
    (folder / "t.prg").write_text("PROGRAM t\n  TOOL spindle\nEND\n")
    assert library.errors_of("t")
    with open(folder / "tools.yaml", "a") as f:
        f.write("  # spindle added below\n")
    text = (folder / "tools.yaml").read_text().replace("frames:", "  spindle: [0, 0, 90, 0, 0, 0]\nframes:")
    (folder / "tools.yaml").write_text(text)
    assert library.errors_of("t") == []


def test_a_calibrated_tool_saved_by_name_is_used_by_a_program(cell, robot):
    from controller.motion.rotations import pose_to_matrix, rpy_to_matrix
    from controller.teach import calibrate_tcp, store

    folder, _, _ = cell
    probe = pose_to_matrix(np.array([0.005, -0.01, 0.16, 0, 0, 0]))
    touches = []
    for tilt in ((0, 0, 0), (30, 0, 0), (0, 30, 90), (-25, -25, 180)):
        world2tcp = np.eye(4)
        world2tcp[:3, :3] = rpy_to_matrix(np.radians(tilt)) @ rpy_to_matrix(np.array([np.pi, 0, 0]))
        world2tcp[:3, 3] = [0.45, 0.0, 0.25]
        touches.append(world2tcp @ np.linalg.inv(probe))
    result = calibrate_tcp(np.array(touches))
    store(folder / "tools.yaml", "TOOL", "probe", result.flange2tcp)
    (folder / "t.prg").write_text("PROGRAM t\n  TOOL probe\n  MOVJ P VJ=10%\nEND\nPOINTS\n"
                                  "  P = JOINT(0, 0, 0, 0, 30, 0)\n")
    library = ProgramLibrary(folder, robot)
    [move] = [a.request for a in dry_run(Interpreter(library.load("t"), robot, library))
              if isinstance(a, Motion)]
    np.testing.assert_allclose(move.tool[:3, 3], probe[:3, 3], atol=1e-6)


def test_the_shipped_table_is_valid():
    from pathlib import Path

    table = load_table(Path(__file__).resolve().parents[2] / "programs" / "tools.yaml")
    assert table.names("TOOL") == ["gripper"] and table.names("FRAME") == ["pallet"]
