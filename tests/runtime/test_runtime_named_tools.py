"""A program using the cell's named tools and frames (tools.yaml) runs on the lockstep cabinet."""

import numpy as np

from controller.language.points import matrix_to_cart
from controller.runtime.kernel.states import State
from controller.teach.table import load_table

TABLE = "tools:\n  gripper: [0, 0, 120, 0, 0, 0]\nframes:\n  table: [450, -100, 200, 0, 0, 30]\n"
Q_A = np.radians([10, 10, 10, 0, 60, 0])
Q_B = np.radians([-15, 20, 5, 10, 50, -10])


def test_a_program_with_tool_and_frame_names_runs_to_its_end(cabinet, op, programs):
    (programs / "tools.yaml").write_text(TABLE)
    table = load_table(programs / "tools.yaml")
    tool, frame = table.transform("TOOL", "gripper"), table.transform("FRAME", "table")

    def cart(q):
        frame2tcp = np.linalg.inv(frame) @ cabinet.robot.fk(q, tool=tool)
        return "CART(" + ", ".join(f"{v:.4f}" for v in matrix_to_cart(frame2tcp)) + ")"

    (programs / "named.prg").write_text(
        "PROGRAM named\n  TOOL gripper\n  FRAME table\n  MOVJ A VJ=50% FINE\n"
        "  MOVL B V=200mm/s FINE\n  MOVL OFFS(B, 0, 0, 30) V=200mm/s FINE\nEND\n"
        f"POINTS\n  A = {cart(Q_A)}\n  B = {cart(Q_B)}\n")
    op.ready("T2")
    op.ok("load_program", program="named")
    cabinet.kernel.observation.recorder.start()
    op.ok("run")
    op.wait_state(State.IDLE, 30.0)
    cabinet.kernel.observation.recorder.stop()
    assert cabinet.kernel.supervisor.program_state == "done" and cabinet.kernel.alarms.active() == []
    rec = cabinet.kernel.observation.recorder.arrays()
    end = cabinet.robot.fk(rec["position"][-1], tool=tool)
    goal = cabinet.robot.fk(Q_B, tool=tool)
    goal[:3, 3] += [0, 0, 0.030]          # OFFS along the table frame's z (= the world's z)
    assert np.linalg.norm(end[:3, 3] - goal[:3, 3]) < 1e-4
    # the MOVL to B went straight for the gripper's TCP
    tcp = cabinet.robot.fk(rec["target"][rec["line"] == 5], tool=tool)[:, :3, 3]
    a, b = tcp[0], tcp[-1]
    off_line = np.linalg.norm(np.cross(tcp - a, b - a), axis=1) / np.linalg.norm(b - a)
    assert off_line.max() < 1e-4
