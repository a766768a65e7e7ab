//! Ground contact (issue 14): a cable partly lying on the ground against the
//! closed-form elastic catenary with seabed contact (Irvine, *Cable
//! Structures*, 1981, §2.5: the grounded part straight and stretched by the
//! horizontal tension, the suspended part a catenary whose vertical tension
//! vanishes at the touchdown point), solved here by its own Newton; a rope
//! at rest on the ground (reaction = weight, no creep); a rope sliding to rest
//! under Coulomb friction (stopping distance v²/(2 μ g)); a rope dropped on
//! the ground loses energy and settles.

mod common;

use common::{Catenary, G};
use nalgebra::{DMatrix, DVector, Vector3};
use tethered_aerostat::fastmath::Simd;
use tethered_aerostat::integrate::Rk4;
use tethered_aerostat::model::{ModelBuilder, NodeBody};
use tethered_aerostat::params::{Environment, Ground, Rope};
use tethered_aerostat::physics::cable::{Cable, ElementProps};
use tethered_aerostat::plant::Plant;

/// Fairlead 2000 m from the anchor and 300 m up, 2030 m of rope: about 360
/// m lie on the ground, at 10 kN of horizontal tension (enough that the
/// lumped elements stay taut across the touchdown's curvature).
const SPAN: f64 = 2000.0;
const RISE: f64 = 300.0;
const L0: f64 = 2030.0;

fn vacuum() -> Environment {
    Environment { air_density_kg_m3: 0.0, ..Environment::default() }
}

fn props() -> ElementProps {
    ElementProps::from_rope(&Rope::default(), 0.0)
}

/// The closed form: (horizontal tension H, fairlead vertical tension V,
/// touchdown x) for a frictionless ground. The suspended length is V/w
/// (zero vertical tension at the touchdown), the grounded L0 − V/w.
fn seabed_reference(w: f64, ea: f64) -> (f64, f64, f64) {
    // For a given H the rise fixes V (z grows with V): bisection; then the
    // span fixes H (the fairlead's x grows with H): bisection again.
    let v_of = |h: f64| {
        let (mut lo, mut hi) = (0.0, w * L0);
        for _ in 0..200 {
            let v = 0.5 * (lo + hi);
            let (_, z) = Catenary { w, ea, l0: v / w, h, v: 0.0 }.point(v / w);
            if z < RISE { lo = v } else { hi = v }
        }
        0.5 * (lo + hi)
    };
    let x_of = |h: f64| {
        let v = v_of(h);
        let ls = v / w;
        let (xs, _) = Catenary { w, ea, l0: ls, h, v: 0.0 }.point(ls);
        ((L0 - ls) * (1.0 + h / ea) + xs, v, xs)
    };
    let (mut lo, mut hi) = (1.0f64, 1e6f64);
    for _ in 0..200 {
        let h = (lo * hi).sqrt();
        if x_of(h).0 < SPAN { lo = h } else { hi = h }
    }
    let h = (lo * hi).sqrt();
    let (_, v, xs) = x_of(h);
    (h, v, SPAN - xs)
}

/// The closed form's position of material point `s` (from the anchor).
fn seabed_point(w: f64, ea: f64, (h, v, td): (f64, f64, f64), s: f64) -> Vector3<f64> {
    let lb = L0 - v / w;
    if s <= lb {
        Vector3::new(s * (1.0 + h / ea), 0.0, 0.0)
    } else {
        let (x, z) = Catenary { w, ea, l0: v / w, h, v: 0.0 }.point(s - lb);
        Vector3::new(td + x, 0.0, z)
    }
}

/// A cable of `n` elements from the anchor (fixed, at the origin) to the
/// fairlead (fixed), free nodes 0..n−1 in between, with ground `ground`.
fn grounded_cable(n: usize, ground: &Ground) -> Plant {
    let n_free = n - 1;
    let bodies = vec![NodeBody::default(); n + 1];
    let fixed = [Vector3::zeros(), Vector3::new(SPAN, 0.0, RISE)];
    let mut nodes = vec![n_free];
    nodes.extend(0..n_free);
    nodes.push(n_free + 1);
    Plant::new(ModelBuilder::new(n_free, bodies, &fixed, vacuum()).cable(Cable::uniform(nodes, props(), L0)).ground(ground).build())
}

/// The static shape by Newton on the in-plane (x, z) residual with a
/// central-difference Jacobian.
fn static_shape(plant: &mut Plant, n: usize) -> Vec<f64> {
    let nf = n - 1;
    let layout = plant.model.layout;
    // Start from the closed form's shape (every element taut); Newton then
    // finds the lumped model's own equilibrium.
    let w = common::mu() * G;
    let reference = seabed_reference(w, common::ea());
    let mut pos: Vec<Vector3<f64>> = (1..n).map(|k| seabed_point(w, common::ea(), reference, L0 * k as f64 / n as f64)).collect();
    let mut q = DVector::from_fn(2 * nf, |r, _| if r < nf { pos[r].x } else { pos[r - nf].z });
    let mut residual = |q: &DVector<f64>, pos: &mut Vec<Vector3<f64>>| {
        for i in 0..nf {
            pos[i] = Vector3::new(q[i], 0.0, q[nf + i]);
        }
        let y = layout.state_at(pos);
        let f = plant.rhs().static_residual(&y);
        DVector::from_fn(2 * nf, |r, _| if r < nf { f[r].x } else { f[r - nf].z })
    };
    for _ in 0..60 {
        let r = residual(&q, &mut pos);
        if r.amax() < 1e-6 {
            break;
        }
        let mut j = DMatrix::zeros(2 * nf, 2 * nf);
        for c in 0..2 * nf {
            let e = 1e-5;
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[c] += e;
            qm[c] -= e;
            let d = (residual(&qp, &mut pos) - residual(&qm, &mut pos)) / (2.0 * e);
            j.set_column(c, &d);
        }
        let zero_cols: Vec<usize> = (0..2 * nf).filter(|&c| j.column(c).amax() == 0.0).collect();
        let dq = j.clone().lu().solve(&(-&r)).unwrap_or_else(|| panic!("Jacobian singular; zero columns {zero_cols:?}, residual {:.3e}", r.amax()));
        // Backtracking on the residual's size.
        let mut step = 1.0;
        loop {
            let trial = &q + &dq * step;
            if residual(&trial, &mut pos).norm() < r.norm() || step < 1e-3 {
                q = trial;
                break;
            }
            step *= 0.5;
        }
    }
    let r = residual(&q, &mut pos);
    assert!(r.amax() < 1e-5, "static Newton did not converge: residual {:.3e} N", r.amax());
    layout.state_at(&pos)
}

/// (horizontal tension at the anchor, fairlead tension, touchdown x, deepest node z)
/// of the lumped cable's static shape. The touchdown is measured from the
/// first two nodes off the ground: the catenary's vertex lies where
/// z = (H/w)(cosh(w (x − x_td)/H) − 1) extrapolates to zero, from each.
fn measure(plant: &mut Plant, y: &[f64], n: usize) -> (f64, f64, f64, f64) {
    let mut dy = vec![0.0; y.len()];
    plant.rhs().evaluate(0.0, y, &mut dy);
    let t = plant.ws.element_tensions_n().to_vec();
    let p = plant.model.node_positions(y);
    let node = |k: usize| if k == 0 { p[n - 1] } else if k == n { p[n] } else { p[k - 1] };
    let w = common::mu() * G;
    let first_el = node(1) - node(0);
    let h = t[0] * first_el.x / first_el.norm();
    // The fairlead holds the last element's pull and half its weight.
    let last = node(n - 1) - node(n);
    let top = (last / last.norm() * t[n - 1] - Vector3::new(0.0, 0.0, 0.5 * w * L0 / n as f64)).norm();
    let lift = 0.05; // well above the 0.11 mm penetration
    let k = (1..n).find(|&k| node(k).z > lift).expect("a suspended part");
    let x_td = node(k).x - h / w * (1.0 + w * node(k).z / h).acosh();
    let deepest = (1..n).map(|k| node(k).z).fold(f64::INFINITY, f64::min);
    (h, top, x_td, deepest)
}

#[test]
fn catenary_with_touchdown_matches_the_closed_form_and_converges() {
    let w = common::mu() * G;
    let (h_ref, v_ref, td_ref) = seabed_reference(w, common::ea());
    let top_ref = h_ref.hypot(v_ref);
    println!("reference: H = {h_ref:.2} N, top tension {top_ref:.2} N, touchdown x = {td_ref:.2} m");
    let mut worst_prev = f64::INFINITY;
    for n in [20, 40, 80] {
        let mut plant = grounded_cable(n, &Ground { friction_coefficient: 0.0, ..Ground::default() });
        let y = static_shape(&mut plant, n);
        let (h, top, td, deepest) = measure(&mut plant, &y, n);
        let rel = [(h - h_ref) / h_ref, (top - top_ref) / top_ref, (td - td_ref) / td_ref];
        let worst = rel.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        println!("n = {n}: H {h:.2} N ({:+.2e}), top {top:.2} N ({:+.2e}), touchdown {td:.2} m ({:+.2e}), deepest node z = {deepest:.2e} m", rel[0], rel[1], rel[2]);
        assert!(worst < 0.01, "off the closed form by {worst:.3e} at {n} elements");
        assert!(worst < worst_prev, "no convergence: {worst:.3e} at {n} elements after {worst_prev:.3e}");
        // The static penetration: g/ω² = 0.11 mm with the defaults.
        let pen = Ground::default().static_penetration_m(G);
        assert!(deepest > -1.5 * pen && deepest < 0.0, "deepest node {deepest} m, penetration g/ω² = {pen} m");
        worst_prev = worst;
    }
}

/// A straight rope of `n` elements of 10 m lying along x at height `z0`,
/// both ends free, in vacuum.
fn loose_rope(n: usize, z0: f64, ground: &Ground) -> (Plant, Vec<f64>) {
    let nodes: Vec<usize> = (0..=n).collect();
    let bodies = vec![NodeBody::default(); n + 1];
    let plant = Plant::new(ModelBuilder::new(n + 1, bodies, &[], vacuum()).cable(Cable::uniform(nodes, props(), 10.0 * n as f64)).ground(ground).build());
    let pos: Vec<Vector3<f64>> = (0..=n).map(|k| Vector3::new(10.0 * k as f64, 0.0, z0)).collect();
    let y = plant.model.layout.state_at(&pos);
    (plant, y)
}

#[test]
fn rope_at_rest_on_the_ground_carries_its_weight_and_does_not_creep() {
    let g = Ground::default();
    let pen = g.static_penetration_m(G);
    let (mut plant, mut y) = loose_rope(10, -pen, &g);
    // Ground reaction of every node = its weight: zero net force.
    let f = plant.rhs().static_residual(&y);
    let weight = common::mu() * 100.0 * G;
    let worst = f.iter().map(|v| v.norm()).fold(0.0, f64::max);
    assert!(worst < 1e-9 * weight, "net force {worst} N on a rope at rest on the ground");
    let mut rk = Rk4::new(y.len());
    for k in 0..2000 {
        rk.step_at(Simd::detect(), &mut plant, k as f64 * 1e-3, 1e-3, &mut y);
    }
    let p = plant.model.node_positions(&y);
    let drift = p.iter().enumerate().map(|(k, q)| (q - Vector3::new(10.0 * k as f64, 0.0, -pen)).norm()).fold(0.0, f64::max);
    assert!(drift < 1e-9, "the rope crept {drift} m in 2 s");
}

#[test]
fn sliding_rope_stops_after_the_coulomb_distance() {
    let g = Ground::default();
    let pen = g.static_penetration_m(G);
    let (mut plant, mut y) = loose_rope(4, -pen, &g);
    let v0 = 2.0;
    let nf = plant.model.n_free();
    for i in 0..nf {
        y[plant.model.layout.velocity_index(i, 0)] = v0;
    }
    let mut rk = Rk4::new(y.len());
    let x0 = plant.model.node_positions(&y)[0].x;
    for k in 0..1000 {
        rk.step_at(Simd::detect(), &mut plant, k as f64 * 1e-3, 1e-3, &mut y);
    }
    let x = plant.model.node_positions(&y)[0].x - x0;
    let expected = v0 * v0 / (2.0 * g.friction_coefficient * G);
    let v_end = plant.model.layout.velocity(&y, 0).x;
    println!("slid {x:.4} m, Coulomb {expected:.4} m, residual speed {v_end:.2e} m/s");
    // The regularisation lets the last few v_s of speed decay viscously:
    // about v_s²/(μ g) of extra travel; the stop itself is within 1 %.
    assert!((x - expected).abs() < 0.01 * expected, "slid {x} m, Coulomb's stopping distance {expected} m");
    assert!(v_end.abs() < g.slip_speed_m_s, "still sliding at {v_end} m/s");
}

#[test]
fn rope_dropped_on_the_ground_loses_energy_and_settles() {
    let g = Ground::default();
    let (mut plant, mut y) = loose_rope(6, 2.0, &g);
    // A slight sideways speed: friction acts too.
    let nf = plant.model.n_free();
    for i in 0..nf {
        y[plant.model.layout.velocity_index(i, 1)] = 0.5;
    }
    let mut rk = Rk4::new(y.len());
    let mut e_prev = plant.rhs().mechanical_energy_j(&y);
    let e0 = e_prev;
    let mut lowest = f64::INFINITY;
    for k in 0..3000 {
        rk.step_at(Simd::detect(), &mut plant, k as f64 * 1e-3, 1e-3, &mut y);
        // The ground spring's energy is not in the mechanical energy: add it.
        let p = plant.model.node_positions(&y);
        let spring: f64 = p.iter().enumerate().map(|(i, q)| if q.z < 0.0 { 0.5 * g.stiffness_per_mass_n_m_kg * common::mu() * if i == 0 || i == nf - 1 { 5.0 } else { 10.0 } * q.z * q.z } else { 0.0 }).sum::<f64>();
        let e = plant.rhs().mechanical_energy_j(&y) + spring;
        lowest = p.iter().map(|q| q.z).fold(lowest, f64::min);
        assert!(e <= e_prev + 1e-6 * e0.abs().max(1.0), "energy rose from {e_prev} J to {e} J at step {k}");
        e_prev = e;
    }
    let speed = (0..nf).map(|i| plant.model.layout.velocity(&y, i).norm()).fold(0.0, f64::max);
    println!("lowest node {lowest:.4} m, final speed {speed:.2e} m/s");
    assert!(speed < 1e-3, "still moving at {speed} m/s after 3 s");
    assert!(lowest > -0.05, "a node went {lowest} m below the ground");
}

/// Hauling-in with friction: a rope whose tail lies free on the ground, reeled
/// in slowly at a fairlead `RISE_F` up. Every grounded node slides toward
/// the touchdown well above the slip speed, so the full Coulomb friction
/// μ w per metre acts against the motion and the grounded tension grows
/// linearly from zero at the tail: H = μ w L_b at the touchdown (Irvine's
/// seabed catenary with friction, the tail tension zero), the suspended part
/// a catenary with that horizontal tension and zero vertical tension at the
/// touchdown. The reference at length L: V from the rise, with L_b = L − V/w.
const RISE_F: f64 = 100.0;
const L_F: f64 = 1066.0;
const HAUL_M_S: f64 = 0.3;
const AVERAGE_S: f64 = 20.0;

fn friction_reference(w: f64, ea: f64, mu: f64, l: f64) -> (f64, f64, f64) {
    let rise_of = |v: f64| {
        let h = mu * w * (l - v / w);
        Catenary { w, ea, l0: v / w, h, v: 0.0 }.point(v / w).1
    };
    let (mut lo, mut hi) = (1.0, 0.99 * w * l);
    for _ in 0..200 {
        let v = 0.5 * (lo + hi);
        if rise_of(v) < RISE_F { lo = v } else { hi = v }
    }
    let v = 0.5 * (lo + hi);
    let h = mu * w * (l - v / w);
    let (xs, _) = Catenary { w, ea, l0: v / w, h, v: 0.0 }.point(v / w);
    (h, v, xs)
}

#[test]
fn hauled_in_catenary_with_friction_matches_the_closed_form_and_converges() {
    let (w, ea) = (common::mu() * G, common::ea());
    // A slip speed far below every grounded node's (≥ 0.06 m/s): the friction
    // then is Coulomb's to 1e-4 (v/√(v² + v_s²)), below the mesh's error.
    let g = Ground { slip_speed_m_s: 1e-3, ..Ground::default() };
    let mu = g.friction_coefficient;
    let (h0, v0, xs0) = friction_reference(w, ea, mu, L_F);
    let lb0 = L_F - v0 / w;
    let fairlead = Vector3::new(lb0 + xs0, 0.0, RISE_F);
    let t_end = 60.0;
    let (h_ref, v_ref, xs_ref) = friction_reference(w, ea, mu, L_F - HAUL_M_S * t_end);
    println!("reference after {t_end} s: H = {h_ref:.2} N, top {:.2} N, touchdown {xs_ref:.2} m from the fairlead", h_ref.hypot(v_ref));
    let mut worst_prev = f64::INFINITY;
    for n in [20, 40, 80] {
        // Free nodes 0..n (the tail is node 0), the fairlead fixed; a winch there.
        let bodies = vec![NodeBody::default(); n + 1];
        let nodes: Vec<usize> = (0..=n).collect();
        let cable = Cable::uniform(nodes, props(), L_F);
        let winch = tethered_aerostat::model::Winch { cable: 0, position: fairlead, base_length_m: L_F };
        let mut plant = Plant::new(ModelBuilder::new(n, bodies, &[fairlead], vacuum()).cable(cable).winch(winch).measured_node(0).ground(&g).build());
        plant.payout_rate_m_s[0] = -HAUL_M_S;
        // Start on the closed form's shape (measured from the tail).
        let shape = |s: f64| {
            if s <= lb0 {
                Vector3::new(s, 0.0, 0.0)
            } else {
                let (x, z) = Catenary { w, ea, l0: v0 / w, h: h0, v: 0.0 }.point(s - lb0);
                Vector3::new(lb0 + x, 0.0, z)
            }
        };
        let pos: Vec<Vector3<f64>> = (0..n).map(|k| shape(L_F * k as f64 / n as f64)).collect();
        let mut y = plant.model.state_at(&pos);
        let mut rk = Rk4::new(y.len());
        let steps = (t_end / 1e-3).round() as usize;
        // The hauled rope rings axially about the quasi-static state: the
        // measures are averaged over the last AVERAGE_S, each sample against
        // the closed form at its own length.
        let (mut sums, mut samples, mut slowest) = ([0.0f64; 3], 0usize, f64::INFINITY);
        for k in 0..steps {
            rk.step_at(Simd::detect(), &mut plant, k as f64 * 1e-3, 1e-3, &mut y);
            let t = (k + 1) as f64 * 1e-3;
            if t <= t_end - AVERAGE_S || (k + 1) % 100 != 0 {
                continue;
            }
            let (h_ref, v_ref, xs_ref) = friction_reference(w, ea, mu, L_F - HAUL_M_S * t);
            let top_ref = h_ref.hypot(v_ref);
            let mut dy = vec![0.0; y.len()];
            plant.rhs().evaluate(t, &y, &mut dy);
            let tn = plant.ws.element_tensions_n().to_vec();
            let p = plant.model.node_positions(&y);
            let lu = (L_F - HAUL_M_S * t) / n as f64;
            // The fairlead: the last element's pull and half its weight.
            let last = p[n - 1] - p[n];
            let top = (last / last.norm() * tn[n - 1] - Vector3::new(0.0, 0.0, 0.5 * w * lu)).norm();
            let h = tn[n - 1] * last.x.abs() / last.norm();
            let kk = (0..n).rev().take_while(|&k| p[k].z > 0.05).last().expect("a suspended part");
            let xs = fairlead.x - (p[kk].x - h / w * (1.0 + w * p[kk].z / h).acosh());
            slowest = (0..n).filter(|&k| p[k].z < 0.0).map(|k| plant.model.layout.velocity(&y, k).norm()).fold(slowest, f64::min);
            for (sum, r) in sums.iter_mut().zip([(h - h_ref) / h_ref, (top - top_ref) / top_ref, (xs - xs_ref) / xs_ref]) {
                *sum += r;
            }
            samples += 1;
        }
        let rel = sums.map(|s| s / samples as f64);
        let worst = rel.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        println!("n = {n}: mean relative error H {:+.2e}, top {:+.2e}, touchdown {:+.2e} over {samples} samples; slowest grounded node {slowest:.3} m/s", rel[0], rel[1], rel[2]);
        assert!(slowest > 5.0 * g.slip_speed_m_s, "a grounded node slides at {slowest} m/s: friction not fully mobilised");
        assert!(worst < 0.01, "off the closed form by {worst:.3e} at {n} elements");
        assert!(worst < worst_prev, "no convergence: {worst:.3e} at {n} elements after {worst_prev:.3e}");
        worst_prev = worst;
    }
}
