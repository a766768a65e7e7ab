//! Independent references shared by the physics tests: Irvine's elastic
//! catenary in closed form (solved by its own Newton, not by the crate's
//! statics), the rope constants from the paper, and small signal helpers.
#![allow(dead_code)]

use std::f64::consts::PI;

/// Samson Spectron rope of the paper, from the paper's numbers (not from `params`).
pub const E_PA: f64 = 1.7e10;
/// Rope density [kg/m³].
pub const RHO_KG_M3: f64 = 840.0;
/// Rope diameter [m].
pub const D_M: f64 = 0.0185;
/// Gravity [m/s²].
pub const G: f64 = 9.81;

/// Axial stiffness EA [N].
pub fn ea() -> f64 {
    E_PA * PI * D_M * D_M / 4.0
}
/// Mass per unstretched length μ [kg/m].
pub fn mu() -> f64 {
    RHO_KG_M3 * PI * D_M * D_M / 4.0
}

/// Irvine's elastic catenary (Irvine, *Cable Structures*, 1981, §2.2) in the
/// Lagrangian coordinate s ∈ [0, L0] of the unstretched cable, from the bottom
/// support at the origin to the top support at (span, rise). `h` is the
/// (constant) horizontal tension, `v` the vertical tension component at the
/// bottom (positive: the cable leaves the bottom support rising), so the
/// vertical component at s is v + w s.
///   x(s) = h s/EA + (h/w) [asinh((v + w s)/h) − asinh(v/h)]
///   z(s) = (v s + w s²/2)/EA + (h/w) [sqrt(1 + ((v + w s)/h)²) − sqrt(1 + (v/h)²)]
#[derive(Debug, Clone, Copy)]
pub struct Catenary {
    /// Weight per unstretched length w [N/m].
    pub w: f64,
    /// Axial stiffness [N].
    pub ea: f64,
    /// Unstretched length [m].
    pub l0: f64,
    /// Horizontal tension [N].
    pub h: f64,
    /// Vertical tension component at the bottom [N].
    pub v: f64,
}

impl Catenary {
    /// (x, z) of the material point s [m].
    pub fn point(&self, s: f64) -> (f64, f64) {
        let (h, v, w, ea) = (self.h, self.v, self.w, self.ea);
        let (a, b) = (v / h, (v + w * s) / h);
        let x = h * s / ea + h / w * (b.asinh() - a.asinh());
        let z = (v * s + 0.5 * w * s * s) / ea + h / w * ((1.0 + b * b).sqrt() - (1.0 + a * a).sqrt());
        (x, z)
    }
    /// Tension magnitude at s [N].
    pub fn tension(&self, s: f64) -> f64 {
        self.h.hypot(self.v + self.w * s)
    }
    /// Tension at the top support [N].
    pub fn top_tension(&self) -> f64 {
        self.tension(self.l0)
    }
    /// Vertical tension component at the top support [N].
    pub fn top_vertical(&self) -> f64 {
        self.v + self.w * self.l0
    }

    /// Derivatives of (x(L0), z(L0)) with respect to (h, v), analytic.
    fn jacobian(&self) -> [[f64; 2]; 2] {
        let (h, v, w, ea, l) = (self.h, self.v, self.w, self.ea, self.l0);
        let (a, b) = (v / h, (v + w * l) / h);
        let (sa, sb) = ((1.0 + a * a).sqrt(), (1.0 + b * b).sqrt());
        let dx_dh = l / ea + (b.asinh() - a.asinh()) / w - (b / sb - a / sa) / w;
        let dx_dv = (1.0 / sb - 1.0 / sa) / w;
        let dz_dh = dx_dv;
        let dz_dv = l / ea + (b / sb - a / sa) / w;
        [[dx_dh, dx_dv], [dz_dh, dz_dv]]
    }

    /// Solves the two end conditions x(L0) = span, z(L0) = rise for (h, v) by
    /// Newton with the analytic Jacobian, starting from a straight taut chord.
    pub fn solve(w: f64, ea: f64, l0: f64, span: f64, rise: f64) -> Catenary {
        let chord = span.hypot(rise);
        let t0 = (ea * (chord / l0 - 1.0)).max(0.1 * w * l0);
        let mut c = Catenary { w, ea, l0, h: t0 * span / chord, v: t0 * rise / chord - 0.5 * w * l0 };
        for _ in 0..100 {
            let (x, z) = c.point(l0);
            let (rx, rz) = (x - span, z - rise);
            if rx.hypot(rz) < 1e-11 * chord {
                return c;
            }
            let j = c.jacobian();
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            let dh = -(j[1][1] * rx - j[0][1] * rz) / det;
            let dv = -(-j[1][0] * rx + j[0][0] * rz) / det;
            // Keep h positive: halve a step that would flip it.
            let mut step = 1.0;
            while c.h + step * dh <= 0.0 {
                step *= 0.5;
            }
            c.h += step * dh;
            c.v += step * dv;
        }
        panic!("closed-form catenary did not converge: {c:?}");
    }

    /// Solves for (h, L0) given the top vertical component `v_top`: the
    /// form in which the antenna's zero-wind statics is posed (the lift fixes
    /// the tethers' vertical pull at the payload). Newton on two unknowns with a
    /// finite-difference Jacobian.
    pub fn solve_for_length(w: f64, ea: f64, v_top: f64, span: f64, rise: f64, l0_guess: f64) -> Catenary {
        let resid = |h: f64, l0: f64| {
            let c = Catenary { w, ea, l0, h, v: v_top - w * l0 };
            let (x, z) = c.point(l0);
            (x - span, z - rise)
        };
        let (mut h, mut l0) = (2.0 * v_top, l0_guess);
        for _ in 0..100 {
            let r = resid(h, l0);
            if r.0.hypot(r.1) < 1e-10 * span {
                return Catenary { w, ea, l0, h, v: v_top - w * l0 };
            }
            let (eh, el) = (1e-6 * h, 1e-7 * l0);
            let rh = resid(h + eh, l0);
            let rl = resid(h, l0 + el);
            let j = [[(rh.0 - r.0) / eh, (rl.0 - r.0) / el], [(rh.1 - r.1) / eh, (rl.1 - r.1) / el]];
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            h -= (j[1][1] * r.0 - j[0][1] * r.1) / det;
            l0 -= (-j[1][0] * r.0 + j[0][0] * r.1) / det;
        }
        panic!("closed-form catenary (h, L0) did not converge");
    }
}

/// Times at which `x(t)` changes sign (linear interpolation between samples);
/// `x` is a displacement from a known equilibrium.
pub fn zero_crossings(t: &[f64], x: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    for k in 1..x.len() {
        let (a, b) = (x[k - 1], x[k]);
        if a != 0.0 && a.signum() != b.signum() {
            out.push(t[k - 1] + (t[k] - t[k - 1]) * a / (a - b));
        }
    }
    out
}

/// Mean period from the zero crossings of a sampled signal: 2 (last − first) / (count − 1).
pub fn period_from_zero_crossings(t: &[f64], x: &[f64]) -> f64 {
    let z = zero_crossings(t, x);
    assert!(z.len() >= 5, "too few zero crossings ({}) to measure a period", z.len());
    2.0 * (z[z.len() - 1] - z[0]) / (z.len() - 1) as f64
}

/// Asserts that the model's rope mass (every node's inertia less the
/// bodies') is μ_t times the tethers' unstretched lengths plus μ_l times the
/// leash's, to 1e-9: what a payout reels in or out leaves or joins the model.
pub fn assert_rope_mass_of_the_unstretched_lengths(sim: &mut tethered_aerostat::Simulator, mu_t: f64, mu_l: f64, leash_m: f64) {
    let lengths = sim.outputs().tether_length_m;
    let m = sim.model();
    let bodies: f64 = m.body_mass_kg.iter().chain(&m.body_added_mass_kg).sum();
    let rope: f64 = sim.node_masses_kg().iter().sum::<f64>() - bodies;
    let expect = mu_t * lengths.iter().sum::<f64>() + mu_l * leash_m;
    assert!((rope - expect).abs() < 1e-9 * expect, "t = {}: rope {rope} kg vs {expect} kg", sim.time());
}
