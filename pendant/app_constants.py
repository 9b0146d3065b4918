"""Names shared by the app and its screens."""

OPERATING_MODES = ("T1", "T2", "AUTO")
FAULT_KINDS = ("following_error", "encoder", "overcurrent", "brake", "collision", "silence", "heartbeat")

SCREEN_KEYS = (
    ("f1", "help", "Help"),
    ("f2", "jog", "Jog"),
    ("f3", "program", "Program"),
    ("f4", "run", "Run"),
    ("f5", "io", "I/O"),
    ("f6", "alarms", "Alarms"),
    ("f7", "drives", "Drives"),
    ("f8", "views", "Views"),
)
