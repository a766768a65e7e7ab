//! Dynamics validation (issue 2, tests 3 and 4): wave propagation in a taut
//! tether against string and rod theory, and conservation of mechanical
//! energy of the whole antenna with every dissipation switched off.

mod common;

use nalgebra::Vector3;
use std::f64::consts::PI;
use tethered_aerostat::integrate::{Integrator, Rk4};
use tethered_aerostat::lar;
use tethered_aerostat::params::{Environment, Params, Rope};
use tethered_aerostat::physics::cable::{Cable, ElementProps};
use tethered_aerostat::model::{ModelBuilder, NodeBody};
use tethered_aerostat::plant::Plant;

/// Stretched length and pretension of the free-vibration tether.
const L: f64 = 1200.0;
const T0: f64 = 20_000.0;
const N: usize = 20;

/// Vacuum without gravity: no drag, no added mass, no sag, so the tether is a
/// straight taut string between its fixed ends.
fn vacuum() -> Environment {
    Environment { gravity_m_s2: 0.0, air_density_kg_m3: 0.0, ..Environment::default() }
}

fn undamped_rope() -> Rope {
    Rope { damping_ratio: 0.0, ..Rope::default() }
}

/// A straight tether of `N` elements along x from (0,0,0) to (L,0,0) at tension
/// T0, its unstretched length L0 = L / (1 + T0/EA); returns the system, the
/// equilibrium state and L0. Free nodes 0..N-1 are the internal nodes.
fn taut_tether() -> (Plant, Vec<f64>, f64) {
    let props = ElementProps::from_rope(&undamped_rope(), 0.0);
    let l0 = L / (1.0 + T0 / common::ea());
    let n_free = N - 1;
    let fixed = [Vector3::zeros(), Vector3::new(L, 0.0, 0.0)];
    let mut nodes = vec![n_free];
    nodes.extend(0..n_free);
    nodes.push(n_free + 1);
    let cable = Cable::uniform(nodes, props, l0);
    let sys = Plant::new(ModelBuilder::new(n_free, vec![NodeBody::default(); N + 1], &fixed, vacuum()).cable(cable).build());
    let at: Vec<Vector3<f64>> = (0..n_free).map(|i| Vector3::new((i + 1) as f64 * L / N as f64, 0.0, 0.0)).collect();
    let y = sys.model.layout.state_at(&at);
    (sys, y, l0)
}

/// Releases the tether from the first mode shape A sin(π s/L) along `axis`
/// (0 = axial x, 2 = transverse z) and returns the measured period [s] of the
/// middle node, integrating `t_end` s with RK4 at `h`.
fn measured_first_mode_period(axis: usize, amplitude: f64, t_end: f64, h: f64) -> f64 {
    let (mut sys, mut y, _) = taut_tether();
    let n_free = N - 1;
    // sin(π i/N) is an exact eigenvector of the uniform fixed-fixed chain, so
    // the release excites this mode alone.
    for i in 0..n_free {
        y[sys.model.layout.position_index(i, axis)] += amplitude * (PI * (i + 1) as f64 / N as f64).sin();
    }
    let mid = N / 2 - 1; // free node at s = L/2
    let rest = if axis == 0 { L / 2.0 } else { 0.0 };
    let mut rk = Rk4::new(y.len());
    let steps = (t_end / h).round() as usize;
    let (mut t, mut x) = (Vec::with_capacity(steps), Vec::with_capacity(steps));
    for k in 0..steps {
        rk.step(&mut sys, k as f64 * h, h, &mut y);
        t.push((k + 1) as f64 * h);
        x.push(y[sys.model.layout.position_index(mid, axis)] - rest);
    }
    common::period_from_zero_crossings(&t, &x)
}

/// Dispersion of the lumped chain: its k-th mode of N elements has
/// ω_k = ω_k,continuous · sin(kπ/2N) / (kπ/2N).
fn chain_dispersion(k: usize) -> f64 {
    let a = k as f64 * PI / (2.0 * N as f64);
    a.sin() / a
}

#[test]
fn axial_wave_speed_is_sqrt_e_over_rho() {
    // Rod theory in the Lagrangian (unstretched) coordinate: c = sqrt(EA/μ) =
    // sqrt(E/ρ_c), first fixed-fixed mode f = c / (2 L0). The lumped chain's
    // first mode is slower by the dispersion factor (0.9990 at 20 elements),
    // which is taken out to recover the wave speed.
    let c_theory = (common::E_PA / common::RHO_KG_M3).sqrt();
    let (_, _, l0) = taut_tether();
    // 0.1 m amplitude: a strain swing of 2.6e-4, far below the 4.4e-3 pretension
    // strain, so the tether never goes slack and the motion stays linear.
    let period = measured_first_mode_period(0, 0.1, 5.0, 1e-4);
    let f = 1.0 / period;
    let f_expected = c_theory / (2.0 * l0) * chain_dispersion(1);
    let c_measured = 2.0 * l0 * f / chain_dispersion(1);
    println!(
        "axial: f measured {f:.5} Hz, expected {f_expected:.5} Hz (chain of {N}); wave speed {c_measured:.1} m/s vs sqrt(E/rho) = {c_theory:.1} m/s ({:+.3} %)",
        100.0 * (c_measured / c_theory - 1.0)
    );
    assert!((c_theory - 4499.0).abs() < 1.0);
    assert!((c_measured / c_theory - 1.0).abs() < 0.005, "axial wave speed {c_measured} m/s");
}

#[test]
fn long_first_transverse_mode_of_a_taut_tether_is_the_string_mode() {
    // String theory: f = sqrt(T/μ_s) / (2L), μ_s = μ L0 / L the mass per
    // stretched length; the chain's first mode is slower by the same dispersion
    // factor as above (0.1 %), included in the expected value.
    let (_, _, l0) = taut_tether();
    let mu_s = common::mu() * l0 / L;
    let f_string = (T0 / mu_s).sqrt() / (2.0 * L);
    let f_expected = f_string * chain_dispersion(1);
    // 1 m amplitude on 1200 m adds ~8 N to the 20 kN tension: no visible shift.
    let period = measured_first_mode_period(2, 1.0, 45.0, 1e-3);
    let f = 1.0 / period;
    println!(
        "transverse: f measured {f:.5} Hz, string theory {f_string:.5} Hz, with chain dispersion {f_expected:.5} Hz ({:+.3} %)",
        100.0 * (f / f_expected - 1.0)
    );
    assert!((f_string - 0.124).abs() < 0.002, "the issue's ~0.12 Hz: {f_string}");
    assert!((f / f_expected - 1.0).abs() < 0.01, "transverse mode {f} Hz vs {f_expected} Hz");
}

/// The antenna with every dissipation off: no air (no drag, no added mass; the
/// buoyancy is a fixed force and stays), undamped ropes, no controller and no
/// winch limits, calm.
fn conservative_antenna() -> lar::Antenna {
    let mut p = Params::default();
    p.environment.air_density_kg_m3 = 0.0;
    p.tether.damping_ratio = 0.0;
    p.leash.damping_ratio = 0.0;
    p.controller.enabled = false;
    // No winch limits: a winch under its minimum tension reels in, doing work.
    p.winch = tethered_aerostat::params::WinchDrive::off();
    p.wind.speed_m_s = 0.0;
    p.turbulence.enabled = false;
    lar::build(&p).expect("antenna builds")
}

/// Largest |E(t) − E(0)| over `t_end` s after displacing the payload by `d`,
/// as a fraction of the perturbation energy E(0) − E_equilibrium.
fn energy_drift(d: Vector3<f64>, h: f64, t_end: f64) -> (f64, f64) {
    let a = conservative_antenna();
    let mut sys = a.plant;
    let mut y = a.y0.clone();
    let e_eq = sys.rhs().mechanical_energy_j(&y);
    for k in 0..3 {
        y[sys.model.layout.position_index(lar::PAYLOAD, k)] += d[k];
    }
    let e0 = sys.rhs().mechanical_energy_j(&y);
    let de = e0 - e_eq;
    let mut rk = Rk4::new(y.len());
    let steps = (t_end / h).round() as usize;
    let every = (0.01 / h).round() as usize;
    let mut worst: f64 = 0.0;
    for k in 0..steps {
        rk.step(&mut sys, k as f64 * h, h, &mut y);
        if (k + 1) % every == 0 {
            worst = worst.max((sys.rhs().mechanical_energy_j(&y) - e0).abs());
        }
    }
    (worst / de, de)
}

#[test]
fn long_mechanical_energy_is_conserved_without_drag_and_damping() {
    // Kinetic + elastic + gravity + buoyancy potential stays constant: the
    // forces are conservative and consistent with the energy. The 1 m kick
    // slackens some element in every direction (the leash's stretch is 0.32 m,
    // the tethers' top elements 0.65 m), so the slack branch is exercised too.
    let dirs = [
        ("+x", Vector3::x()),
        ("+y", Vector3::y()),
        ("+z", Vector3::z()),
        ("-z", -Vector3::z()),
    ];
    for (name, d) in dirs {
        let (fine, de) = energy_drift(d, 1e-4, 20.0);
        let (coarse, _) = energy_drift(d, 1e-3, 20.0);
        println!("payload kicked 1 m {name}: perturbation energy {de:.0} J, max drift over 20 s: {fine:.2e} at 0.1 ms, {coarse:.2e} at 1 ms");
        assert!(de > 1e3, "the kick must store energy");
        assert!(fine < 1e-4, "energy drift {fine:.2e} at 0.1 ms ({name})");
        // Loose bound at 1 ms: RK4 removes θ⁶/72 of a mode's energy per step
        // (|R(iθ)|² = 1 − θ⁶/72 + θ⁸/576, θ = ωh). The stiffest mode, the leash's
        // interior node between two 50 m elements (Gershgorin: ω ≤ 136 rad/s),
        // has θ ≈ 0.14, so even with all the energy in it 20 000 steps lose
        // < 2e-3; the slack impacts add their own O(h²) errors: allow 5e-3.
        assert!(coarse < 5e-3, "energy drift {coarse:.2e} at 1 ms ({name})");
    }
}
