"""The rover models `seed`, `exact` and `slope-limited`: their constants as parameters (the reading of the
paper they implement: README.md, "How the model reads the paper")."""
import math
from dataclasses import asdict, dataclass, field, fields
from typing import ClassVar

from roverbench.problems.errors import ProblemError


def _param(default, unit, doc):
    """A vehicle parameter: its default, unit and meaning (listed by `roverbench problems`)."""
    return field(default=default, metadata={"unit": unit, "doc": doc})


@dataclass(frozen=True)
class Rover:
    """The spec's Mars constants every model shares; subclasses name their MODEL and add their own."""

    MODEL: ClassVar[str]
    OPTIONAL: ClassVar[tuple] = ()     # parameters where None means a derived default
    SIGNED: ClassVar[tuple] = ()       # parameters that may be zero or negative

    m: float = _param(170.0, "kg", "mass")
    g: float = _param(3.71, "m/s^2", "gravity")
    cd: float = _param(0.33, "-", "drag coefficient")
    mu_rr: float = _param(0.6, "-", "rolling-resistance coefficient")
    area: float = _param(3.0, "m^2", "cross-section")
    rho: float = _param(0.0145, "kg/m^3", "atmosphere density")
    v0: float = _param(10.0, "m/s", "initial (nominal) speed")

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None and f.name in self.OPTIONAL:
                continue
            if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
                raise ProblemError(f"vehicle parameter {f.name} must be a finite number, got {value!r}")
            if f.name not in self.SIGNED and value <= 0:
                raise ProblemError(f"vehicle parameter {f.name} must be positive, got {value}")

    @property
    def f_roll(self):
        return self.mu_rr * self.m * self.g

    @property
    def f_drag(self):
        """Drag at v0, rho C_D A v0^2 / 2 [N]."""
        return 0.5 * self.rho * self.cd * self.area * self.v0 ** 2

    def params(self):
        """The parameters as a JSON-able dict with the model's name; seed's omits it (its keys predate the models)."""
        values = asdict(self)
        return values if self.MODEL == "seed" else {"model": self.MODEL, **values}

    def derived(self):
        """The values the OPTIONAL parameters take when None."""
        return {}

    @property
    def slope_limit_deg(self):
        """The steepest passable grade angle [deg]; None: no limit."""
        return None


@dataclass(frozen=True)
class Wheeled(Rover):
    """A rover driven by a torque on each of 4 wheels; torque None is the cruise torque that holds v0 on flat ground."""

    OPTIONAL: ClassVar[tuple] = ("torque",)
    SIGNED: ClassVar[tuple] = ("torque",)

    R: float = _param(0.5, "m", "wheel radius")
    v_min: float = _param(0.5, "m/s", "stall floor")
    torque: float | None = _param(None, "N m", "per-wheel torque; None: the cruise torque R (F_roll + F_drag) / 4")

    @property
    def cruise_torque(self):
        """T* = R (F_roll + F_drag) / 4: zero net force on flat ground."""
        return self.R * (self.f_roll + self.f_drag) / 4.0

    @property
    def f_drive(self):
        """4 T / R [N]."""
        return 4.0 * (self.cruise_torque if self.torque is None else self.torque) / self.R

    def derived(self):
        return {"torque": self.cruise_torque}


@dataclass(frozen=True)
class SeedVehicle(Wheeled):
    """The paper's Eq. 3-5 linearized at v0: v(s) = v0 + (F_net s - m g (H(s) - H(0))) / (m v0)."""

    MODEL: ClassVar[str] = "seed"

    @property
    def f_net(self):
        """F_drive - F_roll - F_drag [N]; exactly 0 at cruise torque."""
        if self.torque is None:
            return 0.0
        return self.f_drive - self.f_roll - self.f_drag

    @property
    def accel(self):
        """dv/ds on flat ground, F_net / (m v0) [1/s]."""
        return self.f_net / (self.m * self.v0)

    @property
    def climb(self):
        """-dv/dH, g / v0 [1/s]: speed lost per metre climbed above the start."""
        return self.g / self.v0

    def speed(self, s, dh):
        """v(s) = v0 + (F_net s - m g (H(s) - H(0))) / (m v0), before the stall floor."""
        return self.v0 + (self.f_net * s - self.m * self.g * dh) / (self.m * self.v0)

    def kernel_args(self):
        return self.v0, self.accel, self.climb, self.v_min


@dataclass(frozen=True)
class ExactVehicle(Wheeled):
    """No linearization: du/ds = (2/m)(F_drive - F_roll) - (rho C_D A / m) u - 2 g dH/ds in u = v^2, stepped exactly."""

    MODEL: ClassVar[str] = "exact"

    def kernel_args(self):
        """(v0, (2/m)(F_drive - F_roll) [m/s^2], b = rho C_D A / m [1/m], g, v_min)."""
        drive = 2.0 * (self.f_drive - self.f_roll) / self.m
        return self.v0, drive, self.rho * self.cd * self.area / self.m, self.g, self.v_min


@dataclass(frozen=True)
class SlopeLimitedVehicle(Rover):
    """A speed-controlled rover: v_k = min(v_max, P / F_k) per interval; slopes steeper than theta_max impassable."""

    MODEL: ClassVar[str] = "slope-limited"
    OPTIONAL: ClassVar[tuple] = ("p_max", "v_max")
    v_min: ClassVar[float] = 0.0      # never stalls: P / F_k > 0

    p_max: float | None = _param(None, "W", "drive power P; None: v0 (F_roll + rho C_D A v0^2 / 2), flat ground at v0")
    v_max: float | None = _param(None, "m/s", "speed limit; None: v0")
    theta_max_deg: float = _param(25.0, "deg", "steepest passable grade angle")

    def __post_init__(self):
        super().__post_init__()
        if not self.theta_max_deg < 90.0:
            raise ProblemError(f"vehicle parameter theta_max_deg must be below 90, got {self.theta_max_deg}")

    @property
    def speed_limit(self):
        return self.v0 if self.v_max is None else self.v_max

    @property
    def power(self):
        return self.v0 * (self.f_roll + self.f_drag) if self.p_max is None else self.p_max

    def derived(self):
        return {"p_max": self.power, "v_max": self.speed_limit}

    @property
    def slope_limit_deg(self):
        return self.theta_max_deg

    def kernel_args(self):
        """Interval time max(ds / v_max, c_l l + c_h dh + c_s ds): (1 / v_max, c_l, c_h, c_s) [s/m]."""
        limit, power = self.speed_limit, self.power
        drag = 0.5 * self.rho * self.cd * self.area * limit ** 2
        weight = self.m * self.g
        return 1.0 / limit, weight * self.mu_rr / power, weight / power, drag / power


VEHICLES = {cls.MODEL: cls for cls in (SeedVehicle, ExactVehicle, SlopeLimitedVehicle)}


def make_vehicle(spec=None):
    """A vehicle from None (seed), a vehicle, or a dict of its parameters with an optional `model` (default seed)."""
    if spec is None:
        return SeedVehicle()
    if isinstance(spec, Rover):
        return spec
    if not isinstance(spec, dict):
        raise ProblemError(f"vehicle must be a dict of parameters, got {type(spec).__name__}")
    spec = dict(spec)
    model = spec.pop("model", "seed")
    if model not in VEHICLES:
        raise ProblemError(f"unknown vehicle model {model!r}; known: {', '.join(VEHICLES)}")
    known = {f.name for f in fields(VEHICLES[model])}
    unknown = sorted(set(spec) - known)
    if unknown:
        raise ProblemError(f"unknown vehicle parameter(s) {', '.join(unknown)} of model {model}; "
                           f"known: {', '.join(sorted(known))}")
    return VEHICLES[model](**spec)
