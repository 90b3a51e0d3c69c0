"""The library's error type: bad input is a ValueError subclass with a one-line message."""


class ProblemError(ValueError):
    """Invalid terrain, vehicle, problem or path input."""
