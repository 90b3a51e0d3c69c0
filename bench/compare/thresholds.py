"""The tolerances of `compare` (no pandas: `roverbench compare --help` shows their defaults)."""
from dataclasses import dataclass


class ThresholdError(ValueError):
    """A compare tolerance out of its range."""


@dataclass(frozen=True)
class Thresholds:
    """What counts as a change: relative mission time, evaluation counts, speed, and the stochastic tests."""
    rtol_time: float = 1e-6
    rtol_evals: float = 0.05
    max_slowdown: float = 1.25
    alpha: float = 0.01
    min_effect: float = 0.01
    success_tau: float = 1e-3
    min_success_drop: float = 0.1

    def __post_init__(self):
        if min(self.rtol_time, self.rtol_evals, self.min_effect, self.success_tau, self.min_success_drop) < 0:
            raise ThresholdError("rtol-time, rtol-evals, min-effect, success-tau and min-success-drop must be >= 0")
        if self.max_slowdown < 1:
            raise ThresholdError(f"max-slowdown must be >= 1, got {self.max_slowdown:g}")
        if not 0 < self.alpha < 1:
            raise ThresholdError(f"alpha must be in (0, 1), got {self.alpha:g}")
