"""The cell's table of named tools and frames (tools.yaml): reading, errors, storing."""

import numpy as np
import pytest

from controller.errors import ProgramError, ProgramErrors
from controller.language.points import cart_to_matrix
from controller.motion.rotations import pose_to_matrix, rotation_angle
from controller.teach.table import (CellTable, entry_values, load_table, parse_table, set_entry,
                                    store)

GOOD = """\
# the cell of hall 2
tools:
  gripper: [0, 0, 100, 0, 0, 0]  # the vacuum gripper
frames:
  table: [600, -200, 150, 0, 0, 90]  # the fixture table
"""


def messages(text):
    _, errors = parse_table(text, "tools.yaml")
    return [f"{e.location}: {e.message}" for e in errors]


def test_a_table_reads_and_looks_up_by_name_in_any_case():
    table, errors = parse_table(GOOD, "tools.yaml")
    assert errors == []
    assert table.names("TOOL") == ["gripper"] and table.names("FRAME") == ["table"]
    np.testing.assert_allclose(table.transform("TOOL", "GRIPPER"), cart_to_matrix([0, 0, 100, 0, 0, 0]))
    assert table.get("FRAME", "Table").line == 5
    assert table.transform("TOOL", "table") is None        # a frame is no tool
    assert table.get("TOOL", "welder") is None


def test_an_empty_or_missing_file_is_an_empty_table(tmp_path):
    assert parse_table("", "t.yaml")[0].names("TOOL") == []
    assert parse_table("tools:\nframes:\n", "t.yaml") == (CellTable("t.yaml"), [])
    assert load_table(tmp_path / "tools.yaml").names("FRAME") == []


@pytest.mark.parametrize("text, expected", [
    ("tools:\n  g: [0, 0, 100, 0, 0]\n",
     "tools.yaml:2:6: tool g needs six values, got 5: write g: [x, y, z, rx, ry, rz] in mm and "
     "degrees"),
    ("tools:\n  g: [0, 0, abc, 0, 0, 0]\n",
     "tools.yaml:2:13: tool g: 'abc' is not a number: write g: [x, y, z, rx, ry, rz] in mm and "
     "degrees"),
    ("frames:\n  f: [0, 0, 1e9, 0, 0, 0]\n",
     "tools.yaml:2:13: frame f: z = 1e9 is outside -10000 .. 10000 mm"),
    ("frames:\n  f: [0, 0, 0, 0, .nan, 0]\n",
     "tools.yaml:2:19: frame f: '.nan' is not a number: write f: [x, y, z, rx, ry, rz] in mm and "
     "degrees"),
    ("tools:\n  2nd: [0, 0, 0, 0, 0, 0]\n",
     "tools.yaml:2:3: '2nd' cannot name a tool: use letters, digits and _, starting with a letter "
     "or _ (no spaces, line breaks, dots or folders)"),
    ("tools:\n  movj: [0, 0, 0, 0, 0, 0]\n",
     "tools.yaml:2:3: 'movj' cannot name a tool: MOVJ is a keyword of the language"),
    ("frames:\n  world: [0, 0, 0, 0, 0, 0]\n",
     "tools.yaml:2:3: 'world' cannot name a frame: WORLD is the built-in frame"),
    ("tools:\n  " + "a" * 70 + ": [0, 0, 0, 0, 0, 0]\n",
     "tools.yaml:2:3: '" + "a" * 40 + "'... cannot name a tool: it has 70 characters, a name at "
     "most 64"),
    ("tools:\n  g: [0, 0, 0, 0, 0, 0]\n  G: [1, 0, 0, 0, 0, 0]\n",
     "tools.yaml:3:3: tool G is defined twice (first at line 2)"),
    ("tools:\n  g: [0, 0, 0, 0, 0, 0]\nframes:\n  g: [1, 0, 0, 0, 0, 0]\n",
     "tools.yaml:4:3: g is already a tool (line 2): a tool and a frame need different names"),
    ("tool:\n  g: [0, 0, 0, 0, 0, 0]\n",
     "tools.yaml:1:1: unknown section 'tool': the sections are 'tools:' and 'frames:'"),
    ("tools:\n  g: [0, 0, 0\n",
     "tools.yaml:3:1: not valid YAML: expected ',' or ']', but got '<stream end>'"),
])
def test_every_problem_is_reported_at_its_line_and_column(text, expected):
    assert messages(text) == [expected]


def test_load_raises_every_problem_together(tmp_path):
    path = tmp_path / "tools.yaml"
    path.write_text("tools:\n  g: [0, 0]\n  h: [x, 0, 0, 0, 0, 0]\n")
    with pytest.raises(ProgramErrors) as info:
        load_table(path)
    assert [e.line for e in info.value.errors] == [2, 3]
    assert str(path) in info.value.errors[0].location


def test_storing_replaces_exactly_one_line_and_keeps_every_other_byte(tmp_path):
    path = tmp_path / "tools.yaml"
    path.write_text(GOOD)
    new = pose_to_matrix(np.array([0.001, 0.002, 0.1234567, 0.0, 0.0, np.radians(30)]))
    entry = store(path, "TOOL", "Gripper", new)
    after = path.read_text()
    old_lines, new_lines = GOOD.splitlines(), after.splitlines()
    assert len(old_lines) == len(new_lines)
    changed = [i for i, (a, b) in enumerate(zip(old_lines, new_lines)) if a != b]
    assert changed == [2]
    assert new_lines[2] == "  Gripper: [1, 2, 123.457, 0, 0, 30]  # the vacuum gripper"
    assert entry.values == (1.0, 2.0, 123.457, 0.0, 0.0, 30.0)
    np.testing.assert_allclose(load_table(path).transform("TOOL", "gripper"), new, atol=1e-6)


def test_storing_a_new_entry_adds_one_line_to_its_section(tmp_path):
    path = tmp_path / "tools.yaml"
    path.write_text(GOOD)
    store(path, "TOOL", "welder", pose_to_matrix(np.array([0, 0, 0.3, 0, 0.5, 0])))
    store(path, "FRAME", "conveyor", np.eye(4))
    after = path.read_text().splitlines()
    assert after[:3] == GOOD.splitlines()[:3]
    assert after[3] == "  welder: [0, 0, 300, 0, 28.6479, 0]"
    assert after[4:6] == GOOD.splitlines()[3:5]
    assert after[6] == "  conveyor: [0, 0, 0, 0, 0, 0]"
    assert load_table(path).names("TOOL") == ["gripper", "welder"]


def test_storing_into_a_missing_file_or_empty_sections_creates_them(tmp_path):
    path = tmp_path / "tools.yaml"
    store(path, "FRAME", "table", pose_to_matrix(np.array([0.6, 0, 0.15, 0, 0, 0])))
    store(path, "TOOL", "gripper", np.eye(4))
    table = load_table(path)
    assert table.names("FRAME") == ["table"] and table.names("TOOL") == ["gripper"]
    assert path.read_text().startswith("# Tools and frames of the cell")
    path.write_text("tools: {}\nframes:\n")
    store(path, "TOOL", "g", np.eye(4))
    store(path, "FRAME", "f", np.eye(4))
    assert load_table(path).names("TOOL") == ["g"] and load_table(path).names("FRAME") == ["f"]


def test_a_file_with_errors_is_left_alone(tmp_path):
    path = tmp_path / "tools.yaml"
    path.write_text("tools:\n  g: [0, 0]\n")
    with pytest.raises(ProgramErrors):
        store(path, "TOOL", "h", np.eye(4))
    assert path.read_text() == "tools:\n  g: [0, 0]\n"
    with pytest.raises(ProgramError, match="WORLD is the built-in frame"):
        set_entry("", "TOOL", "world", (0,) * 6)
    with pytest.raises(ProgramError, match="keyword"):
        set_entry("", "TOOL", "wait", (0,) * 6)


@pytest.mark.parametrize("seed", range(10))
def test_seeded_round_trip_through_the_file(seed, tmp_path):
    rng = np.random.default_rng(seed)
    T = pose_to_matrix(np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-np.pi, np.pi, 3)]))
    store(tmp_path / "tools.yaml", "FRAME", f"f{seed}", T)
    back = load_table(tmp_path / "tools.yaml").transform("FRAME", f"F{seed}")
    assert np.linalg.norm(back[:3, 3] - T[:3, 3]) < 1e-6                 # 0.001 mm
    assert rotation_angle(back[:3, :3], T[:3, :3]) < np.radians(1e-4)
    assert entry_values(back) == entry_values(T)


def test_a_huge_file_is_refused_without_reading_it(tmp_path):
    path = tmp_path / "tools.yaml"
    path.write_text("# " + "x" * 300_000 + "\n")
    with pytest.raises(ProgramError, match="larger than 256 KiB"):
        load_table(path)


def test_sections_and_entries_in_other_yaml_forms(tmp_path):
    assert messages("? [a, b]\n: 1\n") == [
        "tools.yaml:1:3: a section is named by one word: the sections are 'tools:' and 'frames:'"]
    assert messages("- 1\n- 2\n")[0].startswith("tools.yaml:1:1: the file holds two sections")
    assert messages("tools: [1, 2]\n") == [
        "tools.yaml:1:8: 'tools:' holds entries name: [x, y, z, rx, ry, rz]"]
    # an entry written over several lines is replaced by one line, the rest stays
    path = tmp_path / "tools.yaml"
    path.write_text("tools:\n  g:\n    - 0\n    - 0\n    - 100\n    - 0\n    - 0\n    - 0\n"
                    "  h: [1, 0, 0, 0, 0, 0]\n")
    assert load_table(path).get("TOOL", "g").values == (0, 0, 100, 0, 0, 0)
    store(path, "TOOL", "g", np.eye(4))
    assert path.read_text() == "tools:\n  g: [0, 0, 0, 0, 0, 0]\n  h: [1, 0, 0, 0, 0, 0]\n"


@pytest.mark.parametrize("text, expected", [
    ("tools:\nframes:\n", "tools:\n  g: [0, 0, 1, 0, 0, 0]\nframes:\n"),
    ("tools:   # none yet\nframes:\n", "tools:  # none yet\n  g: [0, 0, 1, 0, 0, 0]\nframes:\n"),
    ("tools: {a: [0,0,0,0,0,0]}  # two\n",
     "tools:  # two\n  a: [0, 0, 0, 0, 0, 0]\n  g: [0, 0, 1, 0, 0, 0]\n"),
    ("tools:\n\n# c\nframes:\n  f: [1,0,0,0,0,0]\n",
     "tools:\n  g: [0, 0, 1, 0, 0, 0]\n\n# c\nframes:\n  f: [1,0,0,0,0,0]\n"),
    ("frames:\r\n  f: [1, 0, 0, 0, 0, 0]\r\n",
     "frames:\r\n  f: [1, 0, 0, 0, 0, 0]\r\ntools:\r\n  g: [0, 0, 1, 0, 0, 0]\r\n"),
])
def test_an_empty_or_flow_section_becomes_a_block_with_the_entry(text, expected):
    assert set_entry(text, "TOOL", "g", (0, 0, 1, 0, 0, 0)) == expected
