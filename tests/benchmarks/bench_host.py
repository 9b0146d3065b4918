"""What this machine charges a 250 Hz task: a wake-up, and work done after sleeping.

A realtime cabinet sleeps most of every 4 ms period. On a virtual machine shared with other
guests each wake-up costs CPU of its own, and the work after it runs on caches the host gave to
others meanwhile. How much dearer that makes a stretch of work depends on how much code and
memory it touches, so three kinds of work are measured, each back to back (warm), after
sleeping 3.7 ms and after spinning 3.7 ms (the same time passes, the thread never sleeps):

- ``python_loop``: a few hundred bytecodes on a handful of objects (the least to lose);
- ``numpy_small``: numpy on six-element arrays, as a control cycle does it (each call runs
  through numpy's dispatch, a lot of code for little arithmetic);
- ``kernel_cycle``: the motion kernel's own cycle (servo off, the six emulated drives
  co-simulated, lockstep clock), the cabinet's idle work.

``wake_up_cpu_us`` is the CPU of one ``time.sleep`` of 3.9 ms (the bare clock's whole cost).
The peer each figure compares against is the same work back to back, in the same run; the
host's steal over the run says whether the machine was quiet.

``cycle_split`` (``--split`` prints only it): the kernel cycle's CPU back to back at rest, servo
off and servo on (the cell's default plant, named), split into the kernel's own work and the
co-simulated drives' (the simulation's steps, each timed), the best of several rounds; and in
``parts`` where it goes: the motion kernel, the master outside the drives, the drives outside
their plant, the plant (the axes' servo loops and the arm's dynamics).

Run: ``python tests/benchmarks/bench_host.py`` (about 40 s), ``... --split`` (about 10 s).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from timing import HostShare, cpu_per_call_us  # noqa: E402

PERIOD = 0.004
PAUSE = PERIOD - 0.0003     # the rest of a period, as the cabinet's cycle leaves it
CALLS = 600


def python_loop() -> int:
    total = 0
    for i in range(2000):
        total += i * i
    return total


_A, _B = np.arange(6.0), np.ones(6)
_M, _S = np.ones((6, 5, 5)), np.ones((6, 5, 1))
_L = [float(i) for i in range(6)]


def numpy_small() -> None:
    for _ in range(3):
        c = _A - _B
        np.abs(c) > 0.5
        np.array(_L).tolist()
        np.matmul(_M, _S)
        np.count_nonzero(c)


def wake_up_cpu_us(calls: int = CALLS) -> float:
    """CPU of the calling thread per sleep of the rest of a period [µs]."""
    c0 = time.thread_time()
    for _ in range(calls):
        time.sleep(PERIOD - 0.0001)
    return 1e6 * (time.thread_time() - c0) / calls


def measure(fn) -> dict:
    warm = cpu_per_call_us(fn, CALLS)
    slept = cpu_per_call_us(fn, CALLS, PAUSE)
    spun = cpu_per_call_us(fn, CALLS, PAUSE, spin=True)
    return {"back_to_back_us": round(warm, 1), "after_sleeping_us": round(slept, 1),
            "after_spinning_us": round(spun, 1), "ratio_after_sleeping": round(slept / warm, 2),
            "ratio_after_spinning": round(spun / warm, 2)}


class _Timed:
    """One callable of the cycle timed, every call, in the calling thread's CPU time: the
    simulation's steps (the drives' reception and SYNC handling; the master's own
    ``plant_cpu_seconds`` samples every 7th step, too coarse for a best of rounds), the master's
    cycle, the plant's period. Installed as an instance attribute (the caller looks it up there)
    and taken away again with :meth:`remove`."""

    def __init__(self, owner, name: str):
        self.seconds = 0.0
        self._owner, self._name = owner, name
        self._call = getattr(owner, name)
        setattr(owner, name, self)

    def __call__(self, *args, **kwargs):
        t0 = time.thread_time()
        try:
            return self._call(*args, **kwargs)
        finally:
            self.seconds += time.thread_time() - t0

    def remove(self) -> None:
        delattr(self._owner, self._name)


def _round(kernel, timers: dict, calls: int) -> tuple[float, dict]:
    """CPU per cycle [us] of ``calls`` back-to-back cycles: the total, and each timer's part."""
    before = {k: t.seconds for k, t in timers.items()}
    c0 = time.thread_time()
    for _ in range(calls):
        kernel.cycle()
    total = time.thread_time() - c0
    return 1e6 * total / calls, {k: 1e6 * (t.seconds - before[k]) / calls for k, t in timers.items()}


def _best_split(kernel, drives, rounds: int, calls: int) -> dict:
    """The kernel cycle's CPU per cycle [us], the round with the least total.

    ``total_us``, ``kernel_us`` (the motion kernel and the master) and ``drives_us`` (the
    co-simulated drives, plant included) come from rounds that time only the drives (one timer,
    as this figure has always been measured); ``parts`` from rounds that also time the master's
    cycle and the plant, each part outside the ones within it: ``motion_kernel_us`` (the kernel
    outside the master), ``master_us`` (the master outside the drives), ``drives_us`` (the
    drives outside their plant), ``plant_us`` (the plant's period: the axes' servo loops and
    their dynamics), and ``timed_total_us`` (those rounds' total, the timers' own cost included).
    """
    sim = kernel.master.simulation
    steps = _Timed(sim, "step")
    try:
        total, part = min(_round(kernel, {"drives": steps}, calls) for _ in range(rounds))
    finally:
        steps.remove()
    out = {"total_us": round(total, 1), "kernel_us": round(total - part["drives"], 1),
           "drives_us": round(part["drives"], 1)}
    timers = {"master": _Timed(kernel.master, "cycle"), "drives": _Timed(sim, "step"),
              "plant": _Timed(drives.bank, "step")}
    try:
        timed, p = min(_round(kernel, timers, calls) for _ in range(rounds))
    finally:
        for t in timers.values():
            t.remove()
    plant = p["plant"]
    out["parts"] = {"motion_kernel_us": round(timed - p["master"], 1),
                    "master_us": round(p["master"] - p["drives"], 1),
                    "drives_us": round(p["drives"] - plant, 1), "plant_us": round(plant, 1),
                    "timed_total_us": round(timed, 1)}
    return out


def cycle_split(rounds: int = 15, calls: int = 300) -> dict:
    """The lockstep kernel cycle back to back at rest, servo off and servo on, per part."""
    from controller.runtime.kernel.process import KernelConfig, build_kernel

    cell, kernel = build_kernel(KernelConfig(robot="sr4c", clock="lockstep"), lambda kind, data: None)
    out: dict = {"plant": cell.plant.plant}
    try:
        for _ in range(300):
            kernel.cycle()
        out["servo_off"] = _best_split(kernel, cell.plant, rounds, calls)
        kernel.servo_on()
        for _ in range(300):      # the brakes open, the axes settle at rest
            kernel.cycle()
        out["servo_on"] = _best_split(kernel, cell.plant, rounds, calls)
    finally:
        cell.shutdown()
        kernel.shutdown()
    return out


def main() -> None:
    from controller.runtime.kernel.process import KernelConfig, build_kernel

    if "--split" in sys.argv[1:]:
        host = HostShare()
        split = cycle_split()
        split.update(host.figures())
        print(json.dumps(split, indent=1))
        return

    host = HostShare()
    out: dict = {"period_ms": PERIOD * 1e3,
                 "wake_up_cpu_us": round(wake_up_cpu_us(), 1)}
    out["python_loop"] = measure(python_loop)
    out["numpy_small"] = measure(numpy_small)
    cell, kernel = build_kernel(KernelConfig(robot="sr4c", clock="lockstep"), lambda kind, data: None)
    try:
        for _ in range(300):      # past start-up: the axes at rest, the caches of the code warm
            kernel.cycle()
        out["kernel_cycle"] = measure(kernel.cycle)
    finally:
        cell.shutdown()
        kernel.shutdown()
    wake = out["wake_up_cpu_us"]
    # what the idle cabinet's cyclic thread would cost at 250 Hz on this machine, from these parts
    out["kernel_cycle_at_250_hz_pct"] = round(100 * (out["kernel_cycle"]["after_sleeping_us"] + wake)
                                              * 1e-6 / PERIOD, 1)
    out["kernel_cycle_at_250_hz_if_caches_stayed_pct"] = round(
        100 * (out["kernel_cycle"]["back_to_back_us"] + wake) * 1e-6 / PERIOD, 1)
    out["cycle_split"] = cycle_split()
    out.update(host.figures())
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
