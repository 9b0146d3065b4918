"""The controller cabinet of a simulated SR4C robot cell.

Sub-packages (dependencies point one way, see docs/architecture.md):
``motion`` <- ``robot`` <- ``planner`` <- ``language`` <- ``runtime`` -> ``cell`` -> ``bus``;
``teach`` and ``experiment`` build on ``language`` and ``planner``.
"""

__version__ = "0.1.0"
