"""The `seed` rover model: the paper's Eq. 3-5 linearized at v0 (spec: docs/model.md)."""
from dataclasses import asdict, dataclass, fields

from roverbench.problems.errors import ProblemError


@dataclass(frozen=True)
class SeedVehicle:
    """Mars rover constants; torque None means the cruise torque that holds v0 on flat ground."""

    R: float = 0.5          # wheel radius [m]
    m: float = 170.0        # mass [kg]
    g: float = 3.71         # gravity [m/s^2]
    cd: float = 0.33        # drag coefficient [-]
    mu_rr: float = 0.6      # rolling-resistance coefficient [-]
    area: float = 3.0       # cross-section [m^2]
    rho: float = 0.0145     # atmosphere density [kg/m^3]
    v0: float = 10.0        # initial (nominal) speed [m/s]
    v_min: float = 0.5      # stall floor [m/s]
    torque: float | None = None   # per-wheel torque [N m]

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None and f.name == "torque":
                continue
            if not isinstance(value, (int, float)) or isinstance(value, bool) or not value == value:
                raise ProblemError(f"vehicle parameter {f.name} must be a number, got {value!r}")
            if f.name not in ("torque",) and value <= 0:
                raise ProblemError(f"vehicle parameter {f.name} must be positive, got {value}")

    @property
    def f_roll(self):
        return self.mu_rr * self.m * self.g

    @property
    def f_drag(self):
        return 0.5 * self.rho * self.cd * self.area * self.v0 ** 2

    @property
    def cruise_torque(self):
        """T* = R (F_roll + F_drag) / 4: zero net force on flat ground."""
        return self.R * (self.f_roll + self.f_drag) / 4.0

    @property
    def f_net(self):
        """F_drive - F_roll - F_drag [N]; exactly 0 at cruise torque."""
        if self.torque is None:
            return 0.0
        return 4.0 * self.torque / self.R - self.f_roll - self.f_drag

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

    def params(self):
        """The constants as a JSON-able dict (torque None = cruise)."""
        return asdict(self)


VEHICLES = {"seed": SeedVehicle}


def make_vehicle(spec=None):
    """A vehicle from None, a SeedVehicle, or a dict of SeedVehicle parameters (optional key `model`)."""
    if spec is None:
        return SeedVehicle()
    if isinstance(spec, SeedVehicle):
        return spec
    if not isinstance(spec, dict):
        raise ProblemError(f"vehicle must be a dict of parameters, got {type(spec).__name__}")
    spec = dict(spec)
    model = spec.pop("model", "seed")
    if model not in VEHICLES:
        raise ProblemError(f"unknown vehicle model {model!r}; known: {', '.join(VEHICLES)}")
    known = {f.name for f in fields(SeedVehicle)}
    unknown = sorted(set(spec) - known)
    if unknown:
        raise ProblemError(f"unknown vehicle parameter(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
    return VEHICLES[model](**spec)
