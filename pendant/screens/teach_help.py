"""The help page's section on the teaching tools (appended to the F1 page)."""

TEACH_HELP = """

## Teaching tools

| key | where | what |
|---|---|---|
| Ctrl+F | Program (F3), cursor on a MOVJ/MOVL/MOVC/MOVS line | **move to the point**: a slow joint approach to that motion's target (T1/T2, enabling switch held with F9; letting go stops it; refused in AUTO). For MOVC/MOVS the point under the cursor |
| Ctrl+T | Program (F3), cursor on a motion line | **touch-up** ("modify position"): the current pose becomes that point, written in the TOOL and FRAME in effect at that line; only that point's line in POINTS changes (save the program first) |
| B | Run (F4), program held, T1/T2 | **step back** one instruction along the path just executed, at half speed, on exactly the same path; S steps forward again, C continues. I/O is not undone. The last 32 executed segments are kept |
| U / N | Jog (F2) | the active **named tool** / **user frame** of tools.yaml (each press takes the next; the robot's own tool and the world come first): world and tool jogs then move that tool's TCP, a world jog along the frame's axes (shown under the jog screen) |
| V | Jog (F2) | the position readout shows the **flange** instead of the TCP (V again: the TCP); it reads the active tool's TCP in the active user frame (its title says which) |
| K | Jog (F2) | **calibration**: the jog screen with a wizard for a tool or a user frame |

The run screen shows under the listing the **cycle time**: the last cycle (and whether it
reached the end), the best one in this operating mode (a cycle that was held never counts as
best), the cycle in progress, and per instruction its time in the cycle shown, the best cycle's
time and the difference (the slowest instructions first make it onto the panel). Saving or
touching up the program forgets its figures.

| key | Calibration (K on the jog screen; all jog keys work) |
|---|---|
| M | method: **TCP, 4 points** (touch one fixed point with the tool tip from four or more clearly different orientations, 30° or more apart) → **TCP and Z, X** (four touches, then two poses with the last touch's orientation: the point on the tool's +Z, then on its +X, 10 mm or more away) → **frame, 3 points** (origin, a point on +X, a point in the XY plane on the +Y side) |
| Enter | record the pose of the next touch |
| Backspace | drop the last touch |
| C | calculate: the tool (mm) or frame, the mean and maximum error in mm, and a warning when the orientations are too alike to trust the result |
| Ctrl+S | calculate and save under a name in tools.yaml (programs then use `TOOL name` / `FRAME name`); a result with a warning is saved only after you say so; a frame is touched with the tool active on the jog screen, or the one saved last here |
| Ctrl+W | close |
"""
