"""The motion kernel's own process loads the kernel side only: no interpreter, planner or teach tool."""

from __future__ import annotations

import os

from controller.robot import load_robot
from controller.runtime.kernel.process import KernelConfig
from controller.runtime.service.kernel_port import KernelProcess

NOT_IN_THE_KERNEL = ("controller.language", "controller.planner", "controller.teach", "controller.runtime.service")


def test_the_realtime_kernel_process_loads_no_language_planner_or_teach_module():
    config = KernelConfig("sr4c", clock="realtime", channel=f"kernel-modules-{os.getpid()}")
    port = KernelProcess(config, lambda kind, data: None, load_robot("sr4c"))
    try:
        names = port.call("loaded_modules")
        assert port.call("get_statistics")["pid"] != os.getpid(), "asked the kernel's own process"
    finally:
        port.shutdown()
    assert "controller.runtime.kernel.motion_kernel" in names and "controller.steps" in names
    leaked = [n for n in names if any(n == p or n.startswith(p + ".") for p in NOT_IN_THE_KERNEL)]
    assert leaked == [], f"the kernel's process loaded {leaked}"
