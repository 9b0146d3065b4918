"""The virtual controller: state machine, modes, jog, run/step/hold/stop, E-stop, alarms, I/O, API."""
