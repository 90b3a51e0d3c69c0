"""The formulations a cell can pose: the paper's N waypoints at fixed x, or any polyline (problems.free)."""
FORMULATIONS = ("waypoints", "free")
DEFAULT = "waypoints"       # a cell without the field is this one, so its key keeps what it was
