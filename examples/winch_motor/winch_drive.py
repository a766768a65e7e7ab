"""A winch drive as an FMI 2.0 co-simulation FMU, written with pythonfmu.

This is the "third-party" FMU of the coupled example: a tool other than ours
(pythonfmu, from PyPI) produced it, and it only knows the variable contract of
the aerostat FMU (its ``winchN.tension`` output and ``winchN.payout`` input).

Model (drum angle theta, drum speed omega, both positive paying rope out):

    J domega/dt = T r - tau - b omega          dtheta/dt = omega
    payout      = r theta                      (what feeds the aerostat's winchN.payout)

T is the rope tension at the drum (the aerostat's ``winchN.tension``), r the
drum radius, J the drum and motor inertia seen at the drum, b the viscous
friction and tau the motor torque at the drum, positive when it reels in.

The drive has its own closed-loop length controller, a cascade as in an
industrial winch drive, behind a set-point filter:

    t_f^2 x_ref'' + 2 t_f x_ref' + x_ref = payout_command  (critically damped)
    omega_ref = clamp((x_ref' + k_x (x_ref - payout)) / r, -omega_max, omega_max)
    tau_cmd   = T r + J k_w (omega - omega_ref)        (measured-tension feed-forward)
    tau       = tau_cmd limited to |tau| <= tau_max and P = tau (-omega) <= P_max

The command arrives as a staircase (held over each communication step); the
filter turns it into a smooth reference whose rate feeds the speed loop
forward, so the torque stays continuous and the drive follows ramps without
the lag of the position loop (2 t_f instead). Without it every new set-point
would kick the stiff speed loop and the peak power would measure the
communication step, not the winch.

The speed limit acts on the speed reference. The power limit bounds the
motoring power P = tau (-omega) (reeling in against the load, or pushing rope
out faster than the load pulls it): what the supply must deliver. Braking
while paying out (P < 0, regenerating) is limited by the torque limit only,
as in a drive with a braking resistor or an active front end: a drive that
could not brake at full torque would let the drum run away under the load
once the payout speed exceeded P_max / T. The published follow-up to the
paper held the receiver within 85 cm with 50 kW per winch: 50 kW is the
default.

The tension feed-forward makes the first step harmless when a master hands
the drive a zero tension before the aerostat's first output (fmpy's SSP
master does): the drum then sees the same tension it compensates.

Integration: classical RK4 with the inputs held over the communication step,
in equal sub-steps no longer than ``solver.max_step``; every ``fmi2DoStep``
ends exactly at t + h, whatever h.
"""
import math

from fmu_support import UnitSlave
from pythonfmu import Fmi2Causality, Fmi2Variability
from pythonfmu.enums import Fmi2Status

class WinchDrive(UnitSlave):
    """Drum, motor with torque, speed and power limits, and a length controller."""

    author = "tethered_aerostat examples"
    description = ("Winch drive: drum (radius, inertia, viscous friction) driven by a motor with torque, "
                   "speed and power limits, loaded by the rope tension, tracking a payout command")
    version = "0.1.0"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # Inputs.
        self._var("tension", Fmi2Causality.input, Fmi2Variability.continuous, 0.0, "N",
                  "Rope tension at the drum (the aerostat's winchN.tension)")
        self._var("payout_command", Fmi2Causality.input, Fmi2Variability.continuous, 0.0, "m",
                  "Length command: payout the drive's controller tracks (positive pays out)")
        # Parameters.
        fixed, tunable = Fmi2Variability.fixed, Fmi2Variability.tunable
        par = Fmi2Causality.parameter
        self._var("drum.radius", par, fixed, 0.5, "m", "Drum radius (payout = drum angle x radius)")
        self._var("drum.inertia", par, fixed, 500.0, "kg.m2",
                  "Drum, gearbox and motor-rotor inertia seen at the drum")
        self._var("drum.friction", par, fixed, 200.0, "N.m.s/rad", "Viscous friction at the drum")
        self._var("motor.torque_max", par, tunable, 25000.0, "N.m", "Motor torque limit at the drum")
        self._var("motor.speed_max", par, tunable, 10.0, "rad/s", "Drum speed limit (on the speed reference)")
        self._var("motor.power_max", par, tunable, 50000.0, "W",
                  "Motoring power limit on tau*(-omega); braking is torque-limited only (50 kW: the paper's follow-up)")
        self._var("control.reference_time", par, tunable, 0.02, "s",
                  "Time constant t_f of the critically damped set-point filter on the payout command")
        self._var("control.position_gain", par, tunable, 20.0, "1/s",
                  "Length loop gain k_x: speed reference per metre of payout error")
        self._var("control.speed_gain", par, tunable, 200.0, "1/s",
                  "Speed loop bandwidth k_w (torque J k_w per rad/s of speed error)")
        self._var("solver.max_step", par, fixed, 1e-3, "s", "Longest internal RK4 sub-step")
        # Outputs: initial="exact", start values are those of the drum at rest.
        out, cont = Fmi2Causality.output, Fmi2Variability.continuous
        self._var("payout", out, cont, 0.0, "m", "Rope paid out since the start (drum angle x radius)")
        self._var("speed", out, cont, 0.0, "m/s", "Rope speed (positive paying out)")
        self._var("motor.torque", out, cont, 0.0, "N.m", "Motor torque at the drum (positive reels in)")
        self._var("motor.power", out, cont, 0.0, "W",
                  "Motor mechanical power tau*(-omega): positive motoring, negative regenerating")
        self._var("motor.peak_power", out, cont, 0.0, "W",
                  "Largest motoring power (motor.power > 0) at any internal sub-step since the start")
        self._var("motor.peak_regen_power", out, cont, 0.0, "W",
                  "Largest regenerating (braking) power -motor.power at any internal sub-step since the start")
        self.state = (0.0, 0.0, 0.0, 0.0)  # drum angle, drum speed, filtered command and its rate

    # ---- life cycle ------------------------------------------------------------------------
    def exit_initialization_mode(self):
        for name in ("drum.radius", "drum.inertia", "motor.torque_max", "motor.speed_max", "motor.power_max",
                     "control.reference_time", "control.position_gain", "control.speed_gain", "solver.max_step"):
            if not self.v[name] > 0.0:
                raise ValueError(f"{name} must be positive, got {self.v[name]}")
        if self.v["drum.friction"] < 0.0:
            raise ValueError(f"drum.friction must be 0 or more, got {self.v['drum.friction']}")
        # At rest on the initial payout (0: the equilibrium of the aerostat FMU).
        self.state = (0.0, 0.0, 0.0, 0.0)
        self._initialized = True

    # ---- model -----------------------------------------------------------------------------
    def _torque(self, state, tension):
        """Motor torque at the drum [N m] (positive reels in) in ``state``."""
        theta, omega, x_ref, v_ref = state
        v = self.v
        r = v["drum.radius"]
        w_max = v["motor.speed_max"]
        w_ref = (v_ref + v["control.position_gain"] * (x_ref - r * theta)) / r
        w_ref = min(max(w_ref, -w_max), w_max)
        tau = tension * r + v["drum.inertia"] * v["control.speed_gain"] * (omega - w_ref)
        t_max = v["motor.torque_max"]
        tau = min(max(tau, -t_max), t_max)
        p_max = v["motor.power_max"]
        if -tau * omega > p_max:
            tau = -p_max / omega  # omega != 0 here: the power is zero at rest
        return tau

    def _rates(self, state, tension, command):
        theta, omega, x_ref, v_ref = state
        v = self.v
        tau = self._torque(state, tension)
        tf = v["control.reference_time"]
        return (omega,
                (tension * v["drum.radius"] - tau - v["drum.friction"] * omega) / v["drum.inertia"],
                v_ref,
                (command - x_ref - 2.0 * tf * v_ref) / (tf * tf))

    def do_step(self, current_time, step_size):
        v = self.v
        tension, command = v["tension"], v["payout_command"]
        if not (step_size > 0.0 and math.isfinite(step_size)):
            self.log(f"fmi2DoStep: the communication step must be positive, got {step_size}", Fmi2Status.error)
            return False
        n = max(1, math.ceil(step_size / v["solver.max_step"] - 1e-9))
        dt = step_size / n
        y = self.state
        peak, regen = v["motor.peak_power"], v["motor.peak_regen_power"]
        for _ in range(n):
            k1 = self._rates(y, tension, command)
            k2 = self._rates(tuple(a + 0.5 * dt * b for a, b in zip(y, k1)), tension, command)
            k3 = self._rates(tuple(a + 0.5 * dt * b for a, b in zip(y, k2)), tension, command)
            k4 = self._rates(tuple(a + dt * b for a, b in zip(y, k3)), tension, command)
            y = tuple(a + dt / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4) for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4))
            power = -self._torque(y, tension) * y[1]
            peak, regen = max(peak, power), max(regen, -power)
        if not all(math.isfinite(a) for a in y):
            self.log("fmi2DoStep: the drum state is no longer finite", Fmi2Status.error)
            return False
        self.state = y
        tau = self._torque(y, tension)
        r = v["drum.radius"]
        v["payout"] = r * y[0]
        v["speed"] = r * y[1]
        v["motor.torque"] = tau
        v["motor.power"] = -tau * y[1]
        v["motor.peak_power"] = peak
        v["motor.peak_regen_power"] = regen
        return True
