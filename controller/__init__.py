"""The controller cabinet of a simulated SR4C robot cell.

Sub-packages (dependencies point one way, see DESIGN.md):
``motion`` <- ``robot`` <- ``planner`` <- ``language`` <- ``runtime`` -> ``bus``.
"""

__version__ = "0.1.0"
