"""The paper's winch controller as an FMI 2.0 co-simulation FMU (pythonfmu).

Three independent PID loops, one per winch, on the payload-to-winch distance
(Nahon et al., "Winch Controllers"), with the stabilising sign of
/work/shared/notes/physics.md:

    c_j = k_p (L_d,j - L_j) + k_d (0 - dL_j/dt) + k_i int (L_d,j - L_j) dt

L_j = |p - w_j| is the distance from winch j to the measured payload position p,
dL_j/dt = (p - w_j) . v / L_j its rate from the measured payload velocity v,
L_d,j = |p_d - w_j| the distance at the desired position p_d = R [cos az sin za,
sin az sin za, cos za]. Winch j stands at angle 2 pi (j-1)/3 on the winch
circle (winch 1 on +X), on the ground, as in the aerostat FMU. The output c_j
is the payout command of winch drive j (positive lengthens the tether): the
correction the aerostat FMU's internal PID would add to the unstretched length.

Sampling: the inputs are held over each communication step (zero-order hold).
``fmi2DoStep(t, h)`` integrates the error over [t, t + h] with the error at t
and leaves the command c(t + h) = k_p e(t) + k_d de/dt(t) + k_i I(t + h) on the
outputs: a sampled PID with direct feedthrough of the held inputs.

``controller.start_time``: before it the loops are open (commands 0, no
integration). A master that propagates the initial outputs of the aerostat to
this FMU's inputs before the first step needs none; fmpy's SSP master does not
(it feeds zeros to every input on the first step, i.e. a payload at the
origin, 100 m off), so the SSP's parameter set closes the loops at 1 s, well
before the wind starts at 5 s, while the aerostat still rests at its
equilibrium.
"""
import math

from fmu_support import UnitSlave
from pythonfmu import Fmi2Causality, Fmi2Variability
from pythonfmu.enums import Fmi2Status

N_WINCH = 3

class WinchPid(UnitSlave):
    """Independent PID per winch on the payload-to-winch distance."""

    author = "tethered_aerostat examples"
    description = ("Three independent PID loops on the payload-to-winch distances of the triple-tethered "
                   "aerostat (Nahon et al.); outputs the winch payout commands")
    version = "0.1.0"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        inp, cont = Fmi2Causality.input, Fmi2Variability.continuous
        # Start values: the payload resting at p_d of the default geometry (zenith 0, R = 500 m).
        for axis, start in (("x", 0.0), ("y", 0.0), ("z", 500.0)):
            self._var(f"payload.{axis}", inp, cont, start, "m", f"Measured payload position, {axis.upper()}")
        for axis in "xyz":
            self._var(f"payload.v{axis}", inp, cont, 0.0, "m/s", f"Measured payload velocity, {axis.upper()}")
        par, fixed, tunable = Fmi2Causality.parameter, Fmi2Variability.fixed, Fmi2Variability.tunable
        self._var("controller.kp", par, tunable, 5.0, None, "Proportional gain k_p (dimensionless)")
        self._var("controller.ki", par, tunable, 5.0, "1/s", "Integral gain k_i")
        self._var("controller.kd", par, tunable, 2.0, "s", "Derivative gain k_d")
        self._var("controller.start_time", par, fixed, 0.0,
                  "s", "Time at which the loops close; before it the commands stay 0")
        self._var("payload.zenith", par, fixed, 0.0, "deg", "Desired payload zenith angle")
        self._var("payload.azimuth", par, fixed, 0.0, "deg", "Desired payload azimuth angle")
        self._var("geometry.hemisphere_radius", par, fixed, 500.0, "m",
                  "Hemisphere radius R (payload distance from the reflector centre)")
        self._var("geometry.winch_radius", par, fixed, 1200.0, "m",
                  "Radius of the winch circle (winch 1 on +X, 120 deg apart)")
        out = Fmi2Causality.output
        for j in range(1, N_WINCH + 1):
            self._var(f"winch{j}.payout_command", out, cont, 0.0,
                      "m", f"Payout command of winch {j}: PID correction to its tether length")
        for j in range(1, N_WINCH + 1):
            self._var(f"winch{j}.distance_error", out, cont, 0.0,
                      "m", f"L_d - L of winch {j} at the last sample")
        self.integral = [0.0] * N_WINCH
        self.winches = []
        self.desired = []

    def exit_initialization_mode(self):
        v = self.v
        if not (0.0 <= v["payload.zenith"] < 90.0):
            raise ValueError(f"payload.zenith must be in [0, 90), got {v['payload.zenith']}")
        if not (v["geometry.hemisphere_radius"] > 0.0 and v["geometry.winch_radius"] > 0.0):
            raise ValueError("geometry radii must be positive")
        za, az = math.radians(v["payload.zenith"]), math.radians(v["payload.azimuth"])
        r, rw = v["geometry.hemisphere_radius"], v["geometry.winch_radius"]
        pd = (r * math.cos(az) * math.sin(za), r * math.sin(az) * math.sin(za), r * math.cos(za))
        self.winches = [(rw * math.cos(2 * math.pi * j / N_WINCH), rw * math.sin(2 * math.pi * j / N_WINCH), 0.0)
                        for j in range(N_WINCH)]
        self.desired = [math.dist(pd, w) for w in self.winches]
        self.integral = [0.0] * N_WINCH
        self._initialized = True

    def do_step(self, current_time, step_size):
        v = self.v
        if current_time + step_size <= v["controller.start_time"] + 1e-12:
            return True  # loops still open: commands stay 0
        p = (v["payload.x"], v["payload.y"], v["payload.z"])
        vel = (v["payload.vx"], v["payload.vy"], v["payload.vz"])
        # The part of the step after start_time (all of it once the loops are closed).
        h = min(step_size, current_time + step_size - v["controller.start_time"])
        for j, (w, ld) in enumerate(zip(self.winches, self.desired)):
            d = [pi - wi for pi, wi in zip(p, w)]
            dist = math.sqrt(sum(c * c for c in d))
            if not dist > 0.0:
                self.log(f"fmi2DoStep: payload on winch {j + 1}", Fmi2Status.error)
                return False
            rate = sum(c * vi for c, vi in zip(d, vel)) / dist
            e = ld - dist
            self.integral[j] += e * h
            v[f"winch{j + 1}.payout_command"] = (v["controller.kp"] * e - v["controller.kd"] * rate
                                                 + v["controller.ki"] * self.integral[j])
            v[f"winch{j + 1}.distance_error"] = e
        return True
