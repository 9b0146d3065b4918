"""The client's typed commands, one method per API command (generated from the command table by
``python -m controller.runtime.wire.api_doc``: do not edit; docs/api.md says what each does)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

from controller.runtime.wire.jsonrpc import Reply


class ClientCommands(ABC):
    """``client.servo_on()``, ``client.jog(frame="joint", axis=1, direction=1)``, ...: each sends its
    command with :meth:`request` and returns the :class:`Reply`."""

    @abstractmethod
    def request(self, name: str, args: dict[str, Any]) -> Reply:
        """Send command ``name`` with ``args`` and wait for its reply."""

    def take_control(self, *, force: bool = False) -> Reply:
        """become the controlling session (force: take it from another)"""
        return self.request("take_control", {"force": force})

    def release_control(self, *, force: bool = False) -> Reply:
        """stop being the controlling session"""
        return self.request("release_control", {"force": force})

    def get_state(self) -> Reply:
        """the latest state snapshot (as the `state` event's data)"""
        return self.request("get_state", {})

    def get_statistics(self) -> Reply:
        """cycle counters of the cyclic task: `cycles`, `late_cycles`, `late_after_work` (of those, the
        ones whose previous cycle overran), `long_works` (cycles whose work took over 2 ms: [thread
        busy, thread held]), `longest_work_ms` ([wall, CPU]), `gc` (collections and longest pause per
        generation), `overruns` (skipped periods), `jitter_histogram` (cumulative start-jitter counts,
        `bin_ms` wide), `plant_cpu_seconds` (the emulated drives' CPU in the kernel's thread),
        `slowest_commands` (the kernel commands of the longest single runs between two cycles: runs,
        [wall, CPU] ms)"""
        return self.request("get_statistics", {})

    def get_robot(self) -> Reply:
        """joints, DH table, base, tool, home and period of the robot; `jog`: the jog speeds at 100 %
        (`joint_deg_s` per joint, the TCP's `linear_mm_s` and `angular_deg_s`)"""
        return self.request("get_robot", {})

    def list_programs(self) -> Reply:
        """`data.programs`: names of `*.prg` in the programs folder"""
        return self.request("list_programs", {})

    def read_program(self, *, program: str) -> Reply:
        """`data.text`, `data.path` of one program"""
        return self.request("read_program", {"program": program})

    def check_program(self, *, program: str | None = None, text: str | None = None) -> Reply:
        """`data.errors` of a stored program or of a text"""
        return self.request("check_program", {"program": program, "text": text})

    def monitor_frames(self, *, on: bool, filter: str = '', rows: int = 50) -> Reply:
        """start/stop `frames` events for this session: with each state event the newest `rows` frames
        `filter` passed since the last one (candump's `id:mask`, `id~mask`, hex, comma-separated; empty:
        all) and the counters `seen`, `passed`, `left_out`; the same filter again keeps the counters"""
        return self.request("monitor_frames", {"on": on, "filter": filter, "rows": rows})

    def servo_on(self) -> Reply:
        """enable the six drives (CiA 402 enable sequence)"""
        return self.request("servo_on", {})

    def servo_off(self) -> Reply:
        """disable the drives"""
        return self.request("servo_off", {})

    def set_mode(self, *, mode: str) -> Reply:
        """operating mode; stops motion"""
        return self.request("set_mode", {"mode": mode})

    def enabling(self, *, state: str) -> Reply:
        """the three-position enabling switch; `enabled` must be refreshed at least every 0.25 s"""
        return self.request("enabling", {"state": state})

    def jog(
            self,
            *,
            frame: str,
            axis: int | str,
            direction: int,
            mode: str = 'continuous',
            step: float | None = None,
            speed: float = 100.0,
            tool: str | None = None,
            user_frame: str | None = None,
    ) -> Reply:
        """jog one axis (continuous: repeat every 0.05 s while held; incremental: one step); `tool` /
        `user_frame`: a named tool (its TCP for world and tool jogs) and frame (the axes of a world jog)
        of tools.yaml"""
        return self.request("jog", {"frame": frame, "axis": axis, "direction": direction, "mode": mode, "step": step, "speed": speed, "tool": tool, "user_frame": user_frame})

    def jog_stop(self) -> Reply:
        """stop jogging now (jerk-limited)"""
        return self.request("jog_stop", {})

    def teach(self, *, program: str, point: str) -> Reply:
        """store the current pose as a point of a program (saved atomically)"""
        return self.request("teach", {"program": program, "point": point})

    def touch_up(self, *, program: str, line: int, column: int | None = None) -> Reply:
        """store the current pose into the point of the motion at `line` (for MOVC/MOVS the one under
        `column`), in the TOOL and FRAME in effect there; every other byte stays (saved atomically)"""
        return self.request("touch_up", {"program": program, "line": line, "column": column})

    def move_to_point(self, *, program: str, line: int, column: int | None = None) -> Reply:
        """T1/T2, enabling held: a slow joint move to the point of the motion at `line` (`column` as for
        touch_up), executed like an incremental jog"""
        return self.request("move_to_point", {"program": program, "line": line, "column": column})

    def list_tools(self) -> Reply:
        """the cell's named tools and frames (tools.yaml): `data.tools`, `data.frames` as `{name, values}`
        (mm, deg), `data.errors` of the file"""
        return self.request("list_tools", {})

    def record_touch(self) -> Reply:
        """the pose to record for a calibration touch: `joints` [deg], `flange` and `tcp` poses [mm, deg]
        (the setpoint at rest)"""
        return self.request("record_touch", {})

    def calibrate_tool(
            self,
            *,
            touches: list,
            z: list | None = None,
            x: list | None = None,
            save_as: str | None = None,
    ) -> Reply:
        """TCP from 4 to 16 touches of one fixed point (`touches`: joints [deg] of record_touch); optional
        `z`, `x` (TCP and Z, X); `name` saves it in tools.yaml; `data` has `tool`, `errors_mm`,
        `mean_error_mm`, `max_error_mm`, `warning`"""
        return self.request("calibrate_tool", {"touches": touches, "z": z, "x": x, "save_as": save_as})

    def calibrate_frame(
            self,
            *,
            origin: list,
            on_x: list,
            in_xy: list,
            tool: str | None = None,
            save_as: str | None = None,
    ) -> Reply:
        """user frame from three touches (joints [deg]): origin, a point on +X, a point in the XY plane (+Y
        side), touched with `tool` (a tools.yaml name, null: the robot's tool); `save_as` (a name) saves
        it in tools.yaml"""
        return self.request("calibrate_frame", {"origin": origin, "on_x": on_x, "in_xy": in_xy, "tool": tool, "save_as": save_as})

    def save_program(self, *, program: str, text: str) -> Reply:
        """atomic save; `data.errors` lists checker errors"""
        return self.request("save_program", {"program": program, "text": text})

    def load_program(self, *, program: str) -> Reply:
        """select the program to run (must check clean); `data` has its text, listing and points"""
        return self.request("load_program", {"program": program})

    def run(self, *, from_line: int | None = None) -> Reply:
        """run the loaded program (from a line: approach first)"""
        return self.request("run", {"from_line": from_line})

    def step(self) -> Reply:
        """execute one instruction and hold at its end"""
        return self.request("step", {})

    def step_back(self) -> Reply:
        """T1/T2, a held program: step back one instruction on the path just executed, at reduced speed
        (`step`/`continue` go forward again); `data.line` is where it stops"""
        return self.request("step_back", {})

    def hold(self) -> Reply:
        """jerk-limited stop on the path"""
        return self.request("hold", {})

    def continue_(self) -> Reply:
        """resume on the same path (returns to it first after a stop off it)"""
        return self.request("continue", {})

    def stop(self) -> Reply:
        """abort the program with a controlled stop"""
        return self.request("stop", {})

    def set_override(self, *, percent: float) -> Reply:
        """speed override, applied smoothly"""
        return self.request("set_override", {"percent": percent})

    def estop(self, *, pressed: bool) -> Reply:
        """E-stop button: pressed = quick stop on every drive"""
        return self.request("estop", {"pressed": pressed})

    def reset(self) -> Reply:
        """clear E-stop (once released) and faults; acknowledges alarms"""
        return self.request("reset", {})

    def ack_alarm(self, *, id: int) -> Reply:
        """acknowledge one alarm"""
        return self.request("ack_alarm", {"id": id})

    def set_input(self, *, index: int, value: bool) -> Reply:
        """simulated sensor"""
        return self.request("set_input", {"index": index, "value": value})

    def set_load(self, *, mass: float, cx: float = 0.0, cy: float = 0.0, cz: float = 0.0) -> Reply:
        """the payload on the flange the dynamics assume until a program's LOAD (kg, mm in the flange
        frame)"""
        return self.request("set_load", {"mass": mass, "cx": cx, "cy": cy, "cz": cz})

    def inject_fault(
            self,
            *,
            axis: int,
            kind: str,
            force: float = 50.0,
            direction: list | None = None,
    ) -> Reply:
        """test and training aid (simulated drives only); a `collision` acts at the active tool's tip from
        the next cycle (dynamics plant): `force` [N], `direction` [x, y, z] in world axes (null: against
        the TCP's motion, down when it stands)"""
        return self.request("inject_fault", {"axis": axis, "kind": kind, "force": force, "direction": direction})

    def set_collision_sensitivity(self, *, percent: float | list) -> Reply:
        """collision supervision's sensitivity [%]: one number for every axis or six (100 the default,
        lower more sensitive, 0 off; a program's SUPERVISION overrides it in its section); `data` as
        collision_sensitivity"""
        return self.request("set_collision_sensitivity", {"percent": percent})

    def set_collision_retract(self, *, on: bool, distance_mm: float = 5.0) -> Reply:
        """the reaction after a collision stop (opt-in, off by default): `on`, the arm goes `distance_mm`
        back along its path at reduced speed, then the drives go off with the alarm kept (a program's
        SUPERVISION ... RETRACT= overrides it in its section); `data` as collision_sensitivity"""
        return self.request("set_collision_retract", {"on": on, "distance_mm": distance_mm})

    def collision_sensitivity(self) -> Reply:
        """`data`: `supervised`, `cabinet`, `section` (a program's SUPERVISION or null), `in_force` [%],
        `thresholds_nm` (each axis's static threshold), `limits_nm` (its whole threshold in the last
        cycle), `tool` (the active flange2tcp), `retract_mm` (`cabinet`, `section`, `in_force`: 0 off;
        `last`: how far the last retract went)"""
        return self.request("collision_sensitivity", {})

    def collision_map(self) -> Reply:
        """the sensitivity map now: the smallest force [N] at the active tool's TCP collision supervision
        detects along each world direction (`directions_n`), the weakest direction (`weakest`,
        `weakest_n`; null: blind) and `strongest_n`"""
        return self.request("collision_map", {})

    def identify_load(self, *, duration: float = 6.0) -> Reply:
        """load identification: move to the safe pose and swing axes 3, 5 and 6 (as an incremental jog: T2,
        the enabling switch held; jog_stop stops it) while the drives' torques are recorded; `data`:
        `seconds`, `pose` [deg], `axes`"""
        return self.request("identify_load", {"duration": duration})

    def load_identification(self, *, apply: bool = False) -> Reply:
        """once identify_load's motion has ended: the fit (`mass` [kg], `cog_mm`, `inertia` [kg m^2] or
        null, each with its `*_std`, `residual_rms_nm`, `load`: the LOAD(...) line); `apply`: make it
        the active load (as set_load)"""
        return self.request("load_identification", {"apply": apply})
