//! The linearisation against closed forms (issue 16, validation): small
//! systems built with the ModelBuilder, linearised on the real right-hand
//! side, whose eigenvalues are known exactly; the finite-difference steps'
//! insensitivity; the trim's equilibria; bad input.

use nalgebra::{Complex, Vector3};
use std::f64::consts::PI;
use tethered_aerostat::lar;
use tethered_aerostat::linear::{self, FdSteps, modes};
use tethered_aerostat::model::{ModelBuilder, NodeBody};
use tethered_aerostat::params::{Environment, Params};
use tethered_aerostat::physics::cable::{Cable, ElementProps};
use tethered_aerostat::plant::Plant;

fn env(g: f64) -> Environment {
    Environment { gravity_m_s2: g, air_density_kg_m3: 0.0, ..Environment::default() }
}

fn rope(ea: f64, mu: f64) -> ElementProps {
    ElementProps { ea_n: ea, damping_n_s_m: 0.0, mass_per_length_kg_m: mu, drag_factor_kg_m2: 0.0 }
}

/// The eigenvalues' imaginary parts (ω ≥ 0, one of each pair), sorted; and
/// the largest |Re| relative to |λ| (zero for an undamped system).
fn frequencies(plant: &mut Plant, y: &[f64]) -> (Vec<f64>, f64) {
    let st = FdSteps::for_model(&plant.model);
    let ss = linear::linearise(plant, y, &st).unwrap();
    assert!(ss.residual < 1e-8, "not an equilibrium: residual {}", ss.residual);
    let ev: Vec<Complex<f64>> = modes::eigenvalues(&ss.a).unwrap();
    let re = ev.iter().map(|l| l.re.abs() / l.norm().max(1e-300)).fold(0.0, f64::max);
    let mut w: Vec<f64> = ev.iter().filter(|l| l.im > 0.0).map(|l| l.im).collect();
    w.sort_by(f64::total_cmp);
    (w, re)
}

fn assert_close(what: &str, got: f64, want: f64, rel: f64) {
    assert!(((got - want) / want).abs() < rel, "{what}: {got} against the closed form {want} (rel {:.2e})", (got - want) / want);
}

/// A beaded string: N free masses m between two fixed ends L apart along
/// x, spacing a = L/(N+1), tension T. Transverse (y and z alike):
/// ω_k = 2 sqrt(T/(m a)) sin(kπ/(2(N+1))); axial: the same with T/a
/// replaced by EA/l_u.
#[test]
fn taut_string_transverse_and_axial_modes() {
    const N: usize = 9;
    let (l, t, ea, mu) = (100.0, 5_000.0, 1.0e6, 0.5);
    let a = l / (N + 1) as f64;
    let lu = a / (1.0 + t / ea);
    let m = mu * lu; // half of each neighbour's element
    let fixed = [Vector3::zeros(), Vector3::new(l, 0.0, 0.0)];
    let mut nodes = vec![N];
    nodes.extend(0..N);
    nodes.push(N + 1);
    let model = ModelBuilder::new(N, vec![NodeBody::default(); N + 2], &fixed, env(0.0)).cable(Cable::uniform(nodes, rope(ea, mu), lu * (N + 1) as f64)).build();
    let mut plant = Plant::new(model);
    let at: Vec<Vector3<f64>> = (0..N).map(|i| Vector3::new((i + 1) as f64 * a, 0.0, 0.0)).collect();
    let y = plant.model.layout.state_at(&at);
    let (w, re) = frequencies(&mut plant, &y);
    assert!(re < 1e-9, "an undamped string has imaginary eigenvalues (|Re|/|λ| = {re:.2e})");
    assert_eq!(w.len(), 3 * N);
    let s = |k: usize| (k as f64 * PI / (2.0 * (N + 1) as f64)).sin();
    let mut want: Vec<f64> = (1..=N).flat_map(|k| [2.0 * (t / (m * a)).sqrt() * s(k); 2]).collect();
    want.extend((1..=N).map(|k| 2.0 * (ea / lu / m).sqrt() * s(k)));
    want.sort_by(f64::total_cmp);
    for (k, (g, e)) in w.iter().zip(&want).enumerate() {
        assert_close(&format!("mode {k}"), *g, *e, 1e-6);
    }
}

/// A mass M hanging from a fixed point on an elastic rope: massless, the
/// axial mode is sqrt(EA/(l_u M)) and the pendulum sqrt(g/l) (both
/// directions); with the rope's own mass μ over N = 20 elements the first
/// axial mode is the continuous rod's, β tan β = μL/M with ω = β c/L,
/// c = sqrt(EA/μ), to the chain's dispersion (~1e-4 here).
#[test]
fn mass_on_an_elastic_rope() {
    let (ea, lu, mass, g) = (2.0e5, 50.0, 300.0, 9.81);
    // Massless rope: one element.
    let l = lu * (1.0 + mass * g / ea);
    let top = Vector3::new(0.0, 0.0, 100.0);
    let body = NodeBody { mass_kg: mass, ..NodeBody::default() };
    let model = ModelBuilder::new(1, vec![body, NodeBody::default()], &[top], env(g)).cable(Cable::uniform(vec![1, 0], rope(ea, 0.0), lu)).build();
    let mut plant = Plant::new(model);
    let y = plant.model.layout.state_at(&[top - Vector3::new(0.0, 0.0, l)]);
    let (w, _) = frequencies(&mut plant, &y);
    assert_eq!(w.len(), 3);
    assert_close("pendulum x", w[0], (g / l).sqrt(), 1e-6);
    assert_close("pendulum y", w[1], (g / l).sqrt(), 1e-6);
    assert_close("axial", w[2], (ea / (lu * mass)).sqrt(), 1e-6);

    // Heavy rope: μL/M = 1.
    const N: usize = 20;
    let mu = mass / lu;
    let le = lu / N as f64;
    // Static stretch: element k (from the mass up) holds M g + μ g (k + ½) l_e.
    let mut pos = vec![Vector3::zeros(); N];
    let mut z = top.z;
    for k in (0..N).rev() {
        let tension = mass * g + mu * g * le * (k as f64 + 0.5);
        z -= le * (1.0 + tension / ea);
        pos[k] = Vector3::new(0.0, 0.0, z);
    }
    // Free nodes 0 (the mass) .. N-1, fixed top N; the cable runs from the top down.
    let mut bodies = vec![NodeBody::default(); N + 1];
    bodies[0].mass_kg = mass;
    let nodes: Vec<usize> = std::iter::once(N).chain((0..N).rev()).collect();
    let model = ModelBuilder::new(N, bodies, &[top], env(g)).cable(Cable::uniform(nodes, rope(ea, mu), lu)).build();
    let mut plant = Plant::new(model);
    let y = plant.model.layout.state_at(&pos);
    let st = FdSteps::for_model(&plant.model);
    let ss = linear::linearise(&mut plant, &y, &st).unwrap();
    assert!(ss.residual < 1e-8, "the hand-made statics are not an equilibrium: {}", ss.residual);
    // The axial modes are those whose eigenvectors move along z: take the
    // lowest eigenvalue of the z-block alone (the axial motion decouples).
    let nf = N;
    let idx: Vec<usize> = (0..nf).map(|i| 2 * nf + i).chain((0..nf).map(|i| 5 * nf + i)).collect();
    let az = nalgebra::DMatrix::from_fn(idx.len(), idx.len(), |r, c| ss.a[(idx[r], idx[c])]);
    let wz = modes::eigenvalues(&az).unwrap().iter().filter(|l| l.im > 0.0).map(|l| l.im).fold(f64::INFINITY, f64::min);
    // β tan β = 1 by bisection on (0, π/2).
    let (mut lo, mut hi) = (0.0_f64, PI / 2.0 - 1e-12);
    for _ in 0..100 {
        let b = 0.5 * (lo + hi);
        if b * b.tan() < mu * lu / mass { lo = b } else { hi = b }
    }
    let c = (ea / mu).sqrt();
    assert_close("first axial mode of the heavy rope", wz, lo * c / lu, 1e-3);
}

/// A buoyant sphere on a leash from a ground anchor (the aerostat alone):
/// an inverted pendulum held up by the net lift T = B − m g, so
/// ω² = T / ((m + m_a) l) across the leash (added mass counts in inertia,
/// not in weight), and ω² = EA / (l_u (m + m_a)) along it.
#[test]
fn pendulum_on_a_leash() {
    let (ea, lu, m, buoyancy, g) = (4.57e6, 100.0, 610.0, 40_870.0, 9.81);
    let added = 0.5 * 1.225 * PI * 19.7_f64.powi(3) / 6.0;
    let t = buoyancy - m * g;
    let l = lu * (1.0 + t / ea);
    let anchor = Vector3::new(10.0, -5.0, 0.0);
    let body = NodeBody { mass_kg: m, added_mass_kg: added, buoyancy_n: buoyancy, sphere_diameter_m: 19.7 };
    // Real air: the sphere's drag is quadratic in the speed, so it adds no
    // linear damping in still air.
    let e = Environment { gravity_m_s2: g, ..Environment::default() };
    let model = ModelBuilder::new(1, vec![body, NodeBody::default()], &[anchor], e).cable(Cable::uniform(vec![1, 0], rope(ea, 0.0), lu)).build();
    let mut plant = Plant::new(model);
    let y = plant.model.layout.state_at(&[anchor + Vector3::new(0.0, 0.0, l)]);
    let (w, re) = frequencies(&mut plant, &y);
    assert!(re < 1e-6, "still air adds no linear damping (|Re|/|λ| = {re:.2e})");
    let pend = (t / ((m + added) * l)).sqrt();
    assert_close("pendulum x", w[0], pend, 1e-4);
    assert_close("pendulum y", w[1], pend, 1e-4);
    assert_close("axial", w[2], (ea / (lu * (m + added))).sqrt(), 1e-4);
}

/// The FD steps are on a plateau: halving or doubling them changes the
/// LAR's closed-loop A in 10 m/s wind by less than 1e-6 of its norm on the
/// entries that matter (a column's scale) and its eigenvalues by less than
/// 1e-6 relative in the slow modes.
#[test]
fn fd_steps_are_on_a_plateau() {
    let mut p = Params::scenario_a();
    p.turbulence.enabled = false;
    let (mut plant, y, _) = linear::lar_operating_point(&p).unwrap();
    let steps = FdSteps::for_model(&plant.model);
    let a = linear::linearise(&mut plant, &y, &steps).unwrap().a;
    let slow = |a: &nalgebra::DMatrix<f64>| -> Vec<Complex<f64>> { modes::eigenvalues(a).unwrap().into_iter().filter(|l| l.norm() < 2.0).collect() };
    let base = slow(&a);
    for k in [0.5, 2.0] {
        let ak = linear::linearise(&mut plant, &y, &steps.scaled(k)).unwrap().a;
        for c in 0..a.ncols() {
            let scale = a.column(c).amax().max(1e-12);
            let diff = (a.column(c) - ak.column(c)).amax();
            assert!(diff <= 1e-6 * scale, "column {c} changes by {:.2e} of its scale with the steps × {k}", diff / scale);
        }
        let other = slow(&ak);
        assert_eq!(base.len(), other.len());
        for (x, z) in base.iter().zip(&other) {
            assert!((x - z).norm() <= 1e-6 * x.norm(), "slow eigenvalue {x} moves to {z} with the steps × {k}");
        }
    }
}

/// Trimmed in steady wind, the PID holds the payload at its target (its
/// integrators' equilibrium), while without it the wind pushes the payload
/// downwind; either way the state is an equilibrium.
#[test]
fn trim_holds_the_payload_with_the_pid_and_not_without() {
    let mut p = Params::scenario_a();
    p.turbulence.enabled = false;
    p.wind.direction_deg = 30.0;
    let p_d = Vector3::from(p.geometry.desired_payload_position());
    let (mut plant, y, _) = linear::lar_operating_point(&p).unwrap();
    let st = FdSteps::for_model(&plant.model);
    let ss = linear::linearise(&mut plant, &y, &st).unwrap();
    assert!(ss.residual < 1e-8);
    let off = Vector3::new(ss.z0[0], ss.z0[1], ss.z0[2]) - p_d;
    assert!(off.norm() < 1e-8, "with the PID the payload sits at p_d, off by {off:?}");
    p.controller.enabled = false;
    let (mut plant, y, _) = linear::lar_operating_point(&p).unwrap();
    let st = FdSteps::for_model(&plant.model);
    let ss = linear::linearise(&mut plant, &y, &st).unwrap();
    let off = Vector3::new(ss.z0[0], ss.z0[1], ss.z0[2]) - p_d;
    let downwind = Vector3::new(30f64.to_radians().cos(), 30f64.to_radians().sin(), 0.0);
    assert!(off.dot(&downwind) > 0.3, "the wind pushes the payload downwind: {off:?}");
    assert!((off - downwind * off.dot(&downwind)).xy().norm() < 0.2 * off.dot(&downwind), "and mostly along the wind: {off:?}");
}

/// Bad input is a clear error, never NaN matrices.
#[test]
fn bad_input_is_an_error() {
    let p = Params { turbulence: tethered_aerostat::params::Turbulence { enabled: false, ..Default::default() }, ..Params::default() };
    let antenna = lar::build(&p).unwrap();
    let mut plant = antenna.plant.clone();
    let steps = FdSteps::for_model(&plant.model);
    let mut y = antenna.y0.clone();
    y[3] = f64::NAN;
    assert!(linear::linearise(&mut plant, &y, &steps).unwrap_err().0.contains("not finite"));
    assert!(linear::linearise(&mut plant, &antenna.y0[1..], &steps).is_err());
    assert!(linear::linearise(&mut plant, &antenna.y0, &steps.scaled(0.0)).unwrap_err().0.contains("step"));
    let mut a = nalgebra::DMatrix::<f64>::identity(3, 3);
    a[(1, 2)] = f64::INFINITY;
    assert!(modes::eigenvalues(&a).is_err());
}

/// The eigen-solver on a matrix of known spectrum: S·J·S⁻¹ with J real
/// blocks [[σ, ω], [−ω, σ]] and real roots, S a fixed well-conditioned mix;
/// eigenvalues to 1e-10 relative, eigenvectors with |Av − λv| < 1e-9 |λ|.
#[test]
fn eigen_solver_on_a_known_spectrum() {
    let want = [Complex::new(-0.01, 0.3), Complex::new(-0.01, -0.3), Complex::new(0.0, 0.3), Complex::new(0.0, -0.3), Complex::new(-2.0, 40.0), Complex::new(-2.0, -40.0), Complex::new(-5.0, 0.0), Complex::new(1e-3, 0.0)];
    let n = want.len();
    let mut j = nalgebra::DMatrix::<f64>::zeros(n, n);
    let mut k = 0;
    while k < n {
        if want[k].im != 0.0 {
            let (s, w) = (want[k].re, want[k].im);
            j[(k, k)] = s;
            j[(k + 1, k + 1)] = s;
            j[(k, k + 1)] = w;
            j[(k + 1, k)] = -w;
            k += 2;
        } else {
            j[(k, k)] = want[k].re;
            k += 1;
        }
    }
    let s = nalgebra::DMatrix::from_fn(n, n, |r, c| if r == c { 2.0 } else { ((r * 7 + c * 3) as f64).sin() * 0.5 });
    let a = &s * j * s.clone().try_inverse().unwrap();
    let got = modes::eigenvalues(&a).unwrap();
    for w in &want {
        let best = got.iter().map(|g| (g - w).norm()).fold(f64::INFINITY, f64::min);
        assert!(best < 1e-10 * w.norm().max(1.0), "eigenvalue {w}: nearest found {best:.2e} away ({got:?})");
        let v = modes::eigenvector(&a, *w).unwrap();
        let ac = a.map(|x| Complex::new(x, 0.0));
        let res = (&ac * &v - &v * *w).norm();
        assert!(res < 1e-9 * w.norm().max(1.0), "eigenvector residual {res:.2e} at {w}");
    }
}
