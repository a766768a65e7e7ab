//! Statics validation (issue 2, tests 1 and 2): the lumped-mass static shape of
//! the crate (`statics::hang`, `statics::balance_tethers`) against Irvine's
//! closed-form elastic catenary, solved here by its own Newton
//! (`common::Catenary`), and against the reference numbers of the notes.

mod common;

use common::{Catenary, G};
use nalgebra::Vector3;
use tethered_aerostat::params::{Environment, Rope};
use tethered_aerostat::physics::cable::{Cable, ElementProps};
use tethered_aerostat::statics::{self, HangingCable};
use tethered_aerostat::model::{ModelBuilder, NodeBody};
use tethered_aerostat::plant::Plant;

/// The single-cable case: 1200 m span, 500 m rise. An unstretched length of
/// 1295.5 m puts the closed-form top tension at 20.0 kN.
const SPAN: f64 = 1200.0;
const RISE: f64 = 500.0;
const L0: f64 = 1295.5;

fn rope_props() -> ElementProps {
    ElementProps::from_rope(&Rope::default(), 1.225)
}

fn hang_single(n: usize) -> HangingCable {
    let props = vec![rope_props(); n];
    let lengths = vec![L0 / n as f64; n];
    statics::hang(&props, &lengths, Vector3::zeros(), Vector3::new(SPAN, 0.0, RISE), G).expect("hang converges")
}

fn reference() -> Catenary {
    Catenary::solve(common::mu() * G, common::ea(), L0, SPAN, RISE)
}

#[test]
fn default_rope_is_the_papers_samson_rope() {
    // The references below use the paper's rope numbers directly; make sure the
    // crate's default rope is the same rope.
    let p = rope_props();
    assert!((p.ea_n / common::ea() - 1.0).abs() < 1e-12, "EA {}", p.ea_n);
    assert!((p.mass_per_length_kg_m / common::mu() - 1.0).abs() < 1e-12, "mu {}", p.mass_per_length_kg_m);
}

#[test]
fn closed_form_catenary_solver_is_self_consistent() {
    // The reference itself: the end lands on the support, and the top tension
    // of this case is the "near 20 kN" the issue asks for.
    let c = reference();
    let (x, z) = c.point(L0);
    assert!((x - SPAN).abs() < 1e-6 && (z - RISE).abs() < 1e-6);
    assert!((c.top_tension() - 20_000.0).abs() < 200.0, "top tension {}", c.top_tension());
    // Vertical balance of the whole cable: top minus bottom vertical = weight.
    assert!((c.top_vertical() - c.v - c.w * L0).abs() < 1e-9 * c.w * L0);
}

#[test]
fn single_catenary_top_tension_matches_irvine_and_converges_at_first_order() {
    let c = reference();
    let t_ref = c.top_tension();
    println!("single elastic catenary, span {SPAN} m x rise {RISE} m, L0 = {L0} m");
    println!("closed form: H = {:.2} N, V_bottom = {:.2} N, T_top = {:.2} N", c.h, c.v, t_ref);
    println!(
        "{:>4} {:>12} {:>10} {:>18} {:>12} {:>10} {:>14}",
        "n", "T_top [N]", "err [%]", "err vs T(L0-ds/2)", "H [N]", "H err [%]", "max |dr| [m]"
    );
    let (mut errs, mut mid_errs, mut shape) = (Vec::new(), Vec::new(), Vec::new());
    for n in [5, 10, 20, 40] {
        let cab = hang_single(n);
        let t = cab.tension_n[n - 1];
        let err = (t - t_ref) / t_ref;
        // The notes' explanation of the first-order error: the end element carries
        // the continuous tension at its own midpoint, half an element down.
        let t_mid = c.tension(L0 * (1.0 - 0.5 / n as f64));
        let mid_err = (t - t_mid) / t_mid;
        let h = cab.pull_on_top_n.x.abs();
        // Shape: node k is the material point s = k L0 / n of the continuous cable.
        let dr = (0..=n)
            .map(|k| {
                let (x, z) = c.point(k as f64 * L0 / n as f64);
                (cab.positions[k] - Vector3::new(x, 0.0, z)).norm()
            })
            .fold(0.0, f64::max);
        println!(
            "{n:>4} {t:>12.2} {:>10.4} {:>17.4}% {h:>12.2} {:>10.4} {dr:>14.5}",
            100.0 * err,
            100.0 * mid_err,
            100.0 * (h / c.h - 1.0)
        );
        errs.push(err);
        mid_errs.push(mid_err);
        shape.push(dr);
    }
    assert!(errs[1].abs() < 0.006, "top tension at 10 elements off by {:.3} %", 100.0 * errs[1]);
    for k in 1..errs.len() {
        // error = a/n (half-element offset) + b/n² (shape): each doubling divides
        // it by 2 to 4, tending to 2.
        assert!(errs[k].abs() < errs[k - 1].abs(), "top-tension error does not shrink: {errs:?}");
        let ratio = errs[k - 1] / errs[k];
        assert!((1.8..4.2).contains(&ratio), "error ratio {ratio} on doubling ({errs:?})");
        // With the half-element offset removed, what is left is second order.
        let mid_ratio = mid_errs[k - 1] / mid_errs[k];
        assert!(mid_ratio > 3.0, "mid-element tension error not second order: {mid_errs:?}");
        // The nodes sit on the continuous curve to second order in the element length.
        assert!(shape[k] < shape[k - 1] / 3.0, "shape error does not shrink at second order: {shape:?}");
    }
    let last = errs[2] / errs[3];
    assert!((1.8..2.5).contains(&last), "not asymptotically first order: ratio {last}");
    // At 10 elements the nodes lie within 5 cm of the closed form (the sag is ~20 m).
    assert!(shape[1] < 0.05, "shape off by {} m at 10 elements", shape[1]);
}

#[test]
fn dynamic_force_model_is_in_equilibrium_at_the_static_shape() {
    // The dynamic right-hand side and the statics must describe the same forces:
    // a system built at the hang() positions feels no net force.
    for n in [10, 40] {
        let cab = hang_single(n);
        // Free nodes 0..n-1 are the internal nodes; the two supports are fixed.
        let n_free = n - 1;
        let bodies = vec![NodeBody::default(); n + 1];
        let fixed = [cab.positions[0], cab.positions[n]];
        let mut nodes = vec![n_free];
        nodes.extend(0..n_free);
        nodes.push(n_free + 1);
        let cable = Cable::uniform(nodes, rope_props(), L0);
        let mut sys = Plant::new(ModelBuilder::new(n_free, bodies, &fixed, Environment::default()).cable(cable).build());
        let y = sys.model.layout.state_at(&cab.positions[1..n]);
        let r = sys.rhs().static_residual(&y);
        let worst = r.iter().map(|f| f.norm()).fold(0.0, f64::max);
        let t_top = cab.tension_n[n - 1];
        println!("n = {n}: worst static residual {worst:.3e} N = {:.2e} of the top tension", worst / t_top);
        assert!(worst < 1e-6 * t_top, "static residual {worst} N at {n} elements");
    }
}

/// The antenna's zero-wind case with no leash: three tethers from winches at
/// 1200 m, 120° apart, to the payload at (0, 0, 500) m, pulled up by the lift
/// less both spheres' weights.
fn lar_up_force() -> f64 {
    40_870.0 - (500.0 + 610.0) * G
}

fn lar_winches() -> Vec<Vector3<f64>> {
    (0..3)
        .map(|j| {
            let a = 2.0 * std::f64::consts::PI * j as f64 / 3.0;
            Vector3::new(1200.0 * a.cos(), 1200.0 * a.sin(), 0.0)
        })
        .collect()
}

const PAYLOAD: Vector3<f64> = Vector3::new(0.0, 0.0, 500.0);

/// Net force of continuous (closed-form) tethers of unstretched lengths `s` on a
/// payload at `p`, at gravity `g`.
fn closed_form_tether_force(s: &[f64], p: Vector3<f64>, g: f64) -> Vector3<f64> {
    let mut f = Vector3::zeros();
    for (j, w) in lar_winches().iter().enumerate() {
        let d = p - w;
        let span = d.xy().norm();
        let e_h = Vector3::new(d.x / span, d.y / span, 0.0);
        let c = Catenary::solve(common::mu() * g, common::ea(), s[j], span, d.z);
        f -= e_h * c.h + Vector3::z() * c.top_vertical();
    }
    f
}

#[test]
fn notes_reference_numbers_agree_with_the_closed_form() {
    // Checks the reference itself: Irvine's closed form with the top vertical
    // pull fixed at a third of the net lift. The notes' numbers come out with
    // standard gravity 9.80665 m/s²; the crate's 9.81 moves them by < 0.03 %,
    // which is nothing next to the 0.6 % and 5 % bars.
    for (g, tol) in [(9.80665, 1e-4), (G, 4e-4)] {
        let up = 40_870.0 - (500.0 + 610.0) * g;
        let c = Catenary::solve_for_length(common::mu() * g, common::ea(), up / 3.0, 1200.0, 500.0, 1290.0);
        let d = 0.01;
        let s = [c.l0; 3];
        let k = |axis: Vector3<f64>| {
            let fp = closed_form_tether_force(&s, PAYLOAD + axis * d, g);
            let fm = closed_form_tether_force(&s, PAYLOAD - axis * d, g);
            -(fp - fm).dot(&axis) / (2.0 * d)
        };
        let (kx, kz) = (k(Vector3::x()), k(Vector3::z()));
        println!(
            "closed form, g = {g}: H = {:.1} N, V_top = {:.1} N, |T_top| = {:.1} N, L0 = {:.3} m, k_x = {kx:.1} N/m, k_z = {kz:.1} N/m",
            c.h,
            c.top_vertical(),
            c.top_tension(),
            c.l0
        );
        assert!((c.h / 20_521.0 - 1.0).abs() < tol, "H {}", c.h);
        assert!((c.top_vertical() / 9_994.0 - 1.0).abs() < tol);
        assert!((c.top_tension() / 22_825.0 - 1.0).abs() < tol, "T {}", c.top_tension());
        assert!((c.l0 - 1294.46).abs() < 0.01, "L0 {}", c.l0);
        assert!((kx / 3665.0 - 1.0).abs() < 2e-3, "k_x {kx}");
        assert!((kz / 1303.0 - 1.0).abs() < 2e-3, "k_z {kz}");
    }
}

/// Net force of the three tethers on the payload node for fixed unstretched
/// lengths `s`, with the payload at `p` (each tether re-hung by `statics::hang`).
fn tether_force(s: &[f64], p: Vector3<f64>, n: usize) -> Vector3<f64> {
    let props = vec![rope_props(); n];
    let mut f = Vector3::zeros();
    for (j, w) in lar_winches().iter().enumerate() {
        let lengths = vec![s[j] / n as f64; n];
        let c = statics::hang(&props, &lengths, *w, p, G).expect("hang");
        // The top element's pull plus the half element weight lumped at the payload.
        f += c.pull_on_top_n - Vector3::z() * (0.5 * G * props[n - 1].mass_per_length_kg_m * lengths[n - 1]);
    }
    f
}

#[test]
fn zero_wind_lar_statics_match_the_notes_reference() {
    let n = 10;
    let props = vec![rope_props(); n];
    let up = Vector3::z() * lar_up_force();
    let (s, shapes) = statics::balance_tethers(&lar_winches(), PAYLOAD, up, &props, G).expect("balance");
    for (j, c) in shapes.iter().enumerate() {
        let t = c.tension_n[n - 1];
        let h = c.pull_on_top_n.xy().norm();
        println!(
            "tether {}: L0 = {:.3} m, T_payload = {:.1} N ({:+.3} % vs 22825), H = {:.1} N ({:+.3} % vs 20521)",
            j + 1,
            s[j],
            t,
            100.0 * (t / 22_825.0 - 1.0),
            h,
            100.0 * (h / 20_521.0 - 1.0)
        );
        assert!((t / 22_825.0 - 1.0).abs() < 0.006, "payload-end tension {t}");
        // H is the same along the whole chain, so it carries no half-element offset.
        assert!((h / 20_521.0 - 1.0).abs() < 0.002, "H {h}");
        // The lumped chain's length differs from the continuous one at second order.
        assert!((s[j] - 1294.46).abs() < 0.1, "unstretched length {}", s[j]);
    }

    // Payload stiffness: lengths held, payload moved by ±δ, tethers re-hung.
    let d = 0.01;
    let k = |axis: Vector3<f64>| {
        let fp = tether_force(&s, PAYLOAD + axis * d, n);
        let fm = tether_force(&s, PAYLOAD - axis * d, n);
        -(fp - fm).dot(&axis) / (2.0 * d)
    };
    let (kx, ky, kz) = (k(Vector3::x()), k(Vector3::y()), k(Vector3::z()));
    println!("payload stiffness: k_x = {kx:.1} N/m (ref 3665), k_y = {ky:.1} N/m, k_z = {kz:.1} N/m (ref 1303)");
    assert!((kx / 3665.0 - 1.0).abs() < 0.05, "k_x {kx}");
    // Three tethers 120° apart: the horizontal stiffness is isotropic.
    assert!((ky / kx - 1.0).abs() < 1e-3, "k_y {ky} vs k_x {kx}");
    assert!((kz / 1303.0 - 1.0).abs() < 0.05, "k_z {kz}");
}
