"""CANopen on python-can: the master, emulated CiA 402 servo drives, clocks, bus logs."""
