"""Names shared by the app and its screens."""

OPERATING_MODES = ("T1", "T2", "AUTO")
FAULT_KINDS = ("following_error", "encoder", "overcurrent", "brake", "collision", "silence", "heartbeat")
