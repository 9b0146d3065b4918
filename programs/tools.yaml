# Tools and frames of the cell: TOOL name / FRAME name in the programs of this folder.
# x, y, z, rx, ry, rz in mm and degrees (RPY Z-Y-X), as TOOL(...) and FRAME(...) in a
# POINTS table: a tool is its TCP on the flange, a frame is a user frame in the world.
tools:
  gripper: [0, 0, 100, 0, 0, 0]   # the vacuum gripper of pick_place and palletise
frames:
  pallet: [300, -100, 150, 0, 0, 0]
