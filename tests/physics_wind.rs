//! Turbulence validation (issue 2, test 5): the frozen von Kármán field's
//! sample variance along a long spatial record against σ² from the notes'
//! intensity laws (computed here, not by the crate), and its reproducibility.

use tethered_aerostat::wind::turbulence::GustField;

const H_G: f64 = 500.0;
/// Gradient wind of scenario A [m/s].
const U_G: f64 = 10.0;

/// Mean wind of the notes: U = U_g (h/h_g)^0.19 below h_g.
fn mean_speed(h: f64) -> f64 {
    if h >= H_G { U_G } else { U_G * (h / H_G).powf(0.19) }
}

/// σ_u, σ_v, σ_w [m/s] at height h from the notes' laws:
/// σ_u/U = 0.1 (h ≥ 300 m), 0.1 + 4.328e-9 (300 − h)³ below;
/// σ_v/σ_u = 0.7 + h/1000, σ_w/σ_u = 0.25 + h/400 below 300 m, 1 above.
fn sigma_notes(h: f64) -> [f64; 3] {
    let u = mean_speed(h);
    let su = u * if h >= 300.0 { 0.1 } else { 0.1 + 4.328e-9 * (300.0 - h).powi(3) };
    let (rv, rw) = if h >= 300.0 { (1.0, 1.0) } else { (0.7 + h / 1000.0, 0.25 + h / 400.0) };
    [su, su * rv, su * rw]
}

/// Sample variances of (u, v, w) [m²/s²] along x ∈ [0, length) at fixed t
/// (frozen field), height h, `samples` points.
fn record_variance(field: &GustField, h: f64, length: f64, samples: usize) -> [f64; 3] {
    let u = mean_speed(h);
    let dx = length / samples as f64;
    let (mut sum, mut sum2) = ([0.0; 3], [0.0; 3]);
    for k in 0..samples {
        let g = field.gust_over_u(k as f64 * dx, h, 0.0);
        for c in 0..3 {
            let v = g[c] * u;
            sum[c] += v;
            sum2[c] += v * v;
        }
    }
    let n = samples as f64;
    std::array::from_fn(|c| sum2[c] / n - (sum[c] / n).powi(2))
}

#[test]
fn long_gust_variance_matches_sigma_squared_of_the_intensity_laws() {
    // The longest component (Ω ≈ 1.5e-4 rad/m) has a 40 km wavelength: 1200 km
    // holds ~30 of them. The 2 m spacing aliases the shortest waves (1.4 m),
    // which does not bias a variance: no wave number sits on a multiple of
    // 2π/Δx. What is left is the 50-band quadrature of the spectrum: the part
    // below Ω_0 = 1e-4 (≈ 2 L_u Ω_0/π ≈ 2 % of u at 450 m) and above 4.5 rad/m
    // (≈ 3 % of w at 100 m) is missing, and each band is sampled at one random Ω.
    let (length, samples) = (1.2e6, 600_000);
    println!("{:>6} {:>5} {:>4} {:>12} {:>12} {:>9}", "seed", "h [m]", "c", "variance", "sigma^2", "ratio");
    for seed in [1u64, 2, 3] {
        let field = GustField::new(seed, H_G);
        for h in [100.0, 450.0] {
            let var = record_variance(&field, h, length, samples);
            let sig = sigma_notes(h);
            for (c, name) in ["u", "v", "w"].iter().enumerate() {
                let s2 = sig[c] * sig[c];
                let ratio = var[c] / s2;
                println!("{seed:>6} {h:>5.0} {name:>4} {:>12.5} {s2:>12.5} {ratio:>9.4}", var[c]);
                assert!((ratio - 1.0).abs() < 0.05, "seed {seed}, h = {h} m, {name}: variance {} vs sigma^2 {s2}", var[c]);
            }
        }
    }
}

#[test]
fn same_seed_gives_the_same_gusts_bit_for_bit() {
    let series = |seed: u64| -> Vec<u64> {
        let f = GustField::new(seed, H_G);
        let mut out = Vec::new();
        for k in 0..20_000 {
            let x = -5_000.0 + 0.73 * k as f64;
            let h = 3.0 + (k % 700) as f64; // across the table, kinks at 300 and 400 m included
            let travel = 0.01 * k as f64 * 10.0;
            out.extend(f.gust_over_u(x, h, travel).iter().map(|v| v.to_bits()));
        }
        out
    };
    let a = series(42);
    assert_eq!(a, series(42), "the same seed must reproduce the series bit for bit");
    let b = series(43);
    let differ = a.iter().zip(&b).filter(|(p, q)| p != q).count();
    assert!(differ > a.len() * 99 / 100, "a different seed must give a different series ({differ} of {} differ)", a.len());
    // Non-trivial: the series really fluctuates.
    assert!(a.iter().any(|&v| f64::from_bits(v).abs() > 0.05));
}

#[test]
fn calm_and_ground_level_gusts_are_finite() {
    // Nothing may divide by zero at h → 0 (nodes on the ground).
    let f = GustField::new(1, H_G);
    for h in [0.0, 1e-9, 0.5, 2500.0] {
        for x in [0.0, 1e3, -7e4] {
            assert!(f.gust_over_u(x, h, 0.0).iter().all(|v| v.is_finite()), "h = {h}");
        }
    }
}

/// Regression (review): the frozen field's travel was U·(t − onset) from the
/// current tunable speed, so changing `wind.speed` mid-run shifted the whole
/// gust field at once. The travel is now the integrated wind run.
#[test]
fn regression_a_wind_speed_change_mid_run_does_not_shift_the_gust_field() {
    use tethered_aerostat::lar::PAYLOAD;
    let mut steady = tethered_aerostat::Simulator::new(tethered_aerostat::Params::default()).unwrap();
    let mut gusty = steady.clone();
    steady.advance_to(40.0).unwrap();
    gusty.advance_to(40.0).unwrap();
    let mut w = gusty.state().wind.clone();
    w.speed_m_s = 10.5;
    gusty.set_wind(w).unwrap();
    steady.advance_to(40.02).unwrap();
    gusty.advance_to(40.02).unwrap();
    let (a, b) = (steady.gust_over_u(PAYLOAD), gusty.gust_over_u(PAYLOAD));
    let jump = (0..3).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max);
    // 20 ms at +0.5 m/s moves the field by 1 cm: a change of gust/U well below
    // 1e-3; the old shift of 0.5 m/s × 35 s = 17.5 m changed it by ~0.05.
    assert!(jump < 1e-3, "gust/U at the payload jumped by {jump}: {a:?} vs {b:?}");
    assert!(a.iter().any(|v| v.abs() > 0.01), "the gusts must be on for this test to mean anything");
}

/// Largest payload distance [m] between two runs of `p` up to `t_end`,
/// one following the gust pieces and one evaluating the gust sums at every
/// right-hand-side evaluation (the continuous field), read every 0.1 s.
fn pieces_against_continuous(p: tethered_aerostat::Params, t_end: f64) -> f64 {
    use tethered_aerostat::Simulator;
    let mut pieces = Simulator::new(p.clone()).unwrap();
    let mut exact = Simulator::new(p).unwrap();
    exact.set_exact_gusts(true);
    let mut worst: f64 = 0.0;
    for k in 1..=(t_end * 10.0).round() as usize {
        let t = k as f64 * 0.1;
        pieces.advance_to(t).unwrap();
        exact.advance_to(t).unwrap();
        worst = worst.max((pieces.outputs().payload_m - exact.outputs().payload_m).norm());
    }
    worst
}

/// The cubic gust pieces (30 ms, the default) follow the continuous frozen
/// field: over 20 s of scenario A the payload stays within 0.5 mm of the run
/// that sums the 150 sinusoids at every evaluation, while the gusts move it
/// by centimetres. Holding samples for 10 ms, the old scheme, was off by
/// more than 0.5 mm against re-sampling every millisecond.
#[test]
fn gust_pieces_follow_the_continuous_field() {
    use tethered_aerostat::Params;
    let p = Params::scenario_a();
    let gap = pieces_against_continuous(p.clone(), 20.0);
    assert!(gap < 5e-4, "payload {gap:e} m from the continuous field");
    let mut calm = p.clone();
    calm.turbulence.enabled = false;
    let (mut a, mut b) = (tethered_aerostat::Simulator::new(p).unwrap(), tethered_aerostat::Simulator::new(calm).unwrap());
    a.advance_to(20.0).unwrap();
    b.advance_to(20.0).unwrap();
    let effect = (a.outputs().payload_m - b.outputs().payload_m).norm();
    assert!(effect > 20.0 * gap, "the gusts move the payload by {effect:e} m only: the comparison means nothing");
}

/// In a strong wind the finest pieces shorten (the shortest wave may turn by
/// 1.5 rad per piece at most), and the pieces still follow the field: at
/// 25 m/s within 0.3 % of what the gusts do to the payload (0.11 %
/// measured; pieces joined by straight lines instead were off by 0.58 %).
#[test]
fn gust_pieces_shorten_in_a_strong_wind() {
    use tethered_aerostat::integrate::OdeSystem;
    use tethered_aerostat::{Params, Simulator, lar};
    let mut p = Params::scenario_a();
    p.wind.speed_m_s = 25.0;
    // With the nodes at rest only the turn bound can shorten the pieces:
    // whole milliseconds of 1.5 rad / (Ω_max · 25 m/s) = 13.2 ms.
    let mut a = lar::build(&p).unwrap();
    let y = a.y0.clone();
    a.plant.clock.active = true;
    a.plant.prepare_step(5.0, 5.0, &y);
    let finest = a.plant.pieces.groups.last().expect("pieces started");
    let limit = 1.5 / (GustField::new(1, H_G).max_wave_number() * 25.0);
    assert_eq!(((finest.end_s - finest.start_s) * 1e3).round(), (limit * 1e3).floor(), "a piece of {} s for a limit of {limit} s", finest.end_s - finest.start_s);
    let gap = pieces_against_continuous(p.clone(), 8.0);
    let mut calm = p.clone();
    calm.turbulence.enabled = false;
    let (mut a, mut b) = (Simulator::new(p).unwrap(), Simulator::new(calm).unwrap());
    a.advance_to(8.0).unwrap();
    b.advance_to(8.0).unwrap();
    let effect = (a.outputs().payload_m - b.outputs().payload_m).norm();
    assert!(gap < 0.003 * effect, "payload {gap:e} m from the continuous field at 25 m/s, gust effect {effect:e} m");
}

/// Regression: an importer that sets every tunable at every step (the same
/// wind) must not restart the gust pieces, which would re-sample them and
/// change the run; a real change of the wind does restart them.
#[test]
fn regression_setting_the_same_wind_every_step_changes_nothing() {
    use tethered_aerostat::{Params, Simulator};
    let mut quiet = Simulator::new(Params::scenario_a()).unwrap();
    let mut busy = quiet.clone();
    for k in 1..=700 {
        let t = k as f64 * 0.01;
        let w = busy.state().wind.clone();
        busy.set_wind(w).unwrap();
        quiet.advance_to(t).unwrap();
        busy.advance_to(t).unwrap();
    }
    assert_eq!(quiet.state(), busy.state());
    let mut w = busy.state().wind.clone();
    w.direction_deg += 10.0;
    busy.set_wind(w).unwrap();
    assert!(busy.state().gusts.groups.is_empty(), "a new wind starts the pieces afresh");
}

/// A state whose gust pieces do not fit the model, or hold NaN, is refused.
#[test]
fn a_state_with_broken_gust_pieces_is_refused() {
    use tethered_aerostat::{Params, Simulator};
    let mut sim = Simulator::new(Params::scenario_a()).unwrap();
    sim.advance_to(6.0).unwrap();
    let good = sim.state().clone();
    let mut short = good.clone();
    short.gusts.groups[0].sum.pop();
    assert!(sim.restore(&short).is_err());
    let mut nan = good.clone();
    nan.gusts.groups[2].end[5] = f64::NAN;
    assert!(sim.restore(&nan).is_err());
    let mut backwards = good.clone();
    backwards.gusts.groups[1].end_s = backwards.gusts.groups[1].start_s;
    assert!(sim.restore(&backwards).is_err());
    // Pieces of another time (a state edited by hand, or spliced).
    let mut stale = good.clone();
    stale.t += 10.0;
    assert!(sim.restore(&stale).is_err());
    let mut loose = good.clone();
    let last = loose.gusts.groups.len() - 1;
    loose.gusts.groups[last].end_s = loose.gusts.groups[0].end_s + 1.0;
    assert!(sim.restore(&loose).is_err(), "a finer piece reaching past its coarser one");
    // The finest group's previous piece must join its current one and hold t.
    assert!(good.gusts.previous.is_some(), "six seconds in, a renewal has kept one");
    let mut gap = good.clone();
    if let Some(p) = gap.gusts.previous.as_mut() {
        (p.start_s, p.end_s) = (p.start_s - 0.5, p.end_s - 0.5);
    }
    assert!(sim.restore(&gap).is_err(), "a previous piece that does not join the finest one");
    let mut orphan = good.clone();
    orphan.gusts.groups.clear();
    assert!(sim.restore(&orphan).is_err(), "a previous piece without the others");
    let mut early = good.clone();
    early.t = early.gusts.groups.last().unwrap().start_s - 0.5;
    assert!(sim.restore(&early).is_err(), "a time before the previous piece");
    // A state saved between a renewal ahead and the end of the previous
    // piece (t inside it, before the finest one starts) is a good one.
    let mut inside = good.clone();
    let previous = inside.gusts.previous.as_ref().unwrap();
    inside.t = 0.5 * (previous.start_s + previous.end_s);
    assert!(inside.t < inside.gusts.groups.last().unwrap().start_s);
    sim.restore(&inside).unwrap_or_else(|e| panic!("a time inside the previous piece is refused: {e}"));
    assert!(sim.restore(&good).is_ok());
}

/// The renewal ahead waits while a step still starts inside the previous
/// piece (renewing then would drop the piece that step's first stages need),
/// and bounds such a step by the finest piece's end; from inside the finest
/// piece it renews, keeping that one as the previous.
#[test]
fn a_step_from_inside_the_previous_piece_does_not_renew() {
    use tethered_aerostat::integrate::OdeSystem;
    use tethered_aerostat::{Params, lar};
    let mut a = lar::build(&Params::scenario_a()).unwrap();
    let y = a.y0.clone();
    let sys = &mut a.plant;
    sys.clock = tethered_aerostat::forcing::WindClock { active: true, run_m: 50.0, run_t_s: 10.0 };
    sys.prepare_step(10.0, 10.0, &y); // starts the pieces
    let end = sys.pieces.next_event_s();
    // From 5 ms before the end, a step past it renews ahead.
    let limit = sys.prepare_step(end - 0.005, end + 0.001, &y);
    assert_eq!(sys.pieces.previous_end_s(), end);
    let (finest_start, finest_end) = (sys.pieces.groups.last().unwrap().start_s, sys.pieces.next_event_s());
    assert!((limit - finest_end).abs() < 1e-9 && finest_start == end);
    // A later attempt from inside the previous piece wanting to pass the new
    // end: no renewal, and held to that end.
    let limit = sys.prepare_step(end - 0.002, finest_end + 0.02, &y);
    assert_eq!(sys.pieces.previous_end_s(), end, "renewed while the previous piece was still needed");
    assert!((limit - finest_end).abs() < 1e-9, "{limit} vs {finest_end}");
    // From inside the finest piece it renews.
    sys.prepare_step(finest_start + 0.001, finest_end + 0.001, &y);
    assert_eq!(sys.pieces.previous_end_s(), finest_end);
}

/// Regression (review): the travel U(h)/U_g·run shears the frozen field
/// without bound, so after an hour of wind a node moving up by a centimetre
/// sweeps through metres of it, and pieces carrying the displacement to first
/// order drifted from the field (4.6 mm on the payload, 44 N on a winch over
/// 20 s at 36 km of run; over the 10 s here 3.2 mm and 35 N). The pieces now
/// shorten with the sweep.
#[test]
fn long_regression_gust_pieces_follow_the_field_after_an_hour_of_wind() {
    use tethered_aerostat::{Params, Simulator};
    let mut pieces = Simulator::new(Params::scenario_a()).unwrap();
    pieces.advance_to(10.0).unwrap();
    // An hour at 10 m/s: the same state, the wind having run 36 km.
    let mut s = pieces.state().clone();
    s.wind_run_m = 36_000.0;
    s.gusts.clear();
    pieces.restore(&s).unwrap();
    let mut exact = pieces.clone();
    exact.set_exact_gusts(true);
    let (mut payload, mut tension, mut swing) = (0.0f64, 0.0f64, (f64::INFINITY, f64::NEG_INFINITY));
    for k in 1..=100 {
        let t = 10.0 + k as f64 * 0.1;
        pieces.advance_to(t).unwrap();
        exact.advance_to(t).unwrap();
        let (a, b) = (pieces.outputs(), exact.outputs());
        payload = payload.max((a.payload_m - b.payload_m).norm());
        tension = tension.max((a.winch_tension_n[0] - b.winch_tension_n[0]).abs());
        swing = (swing.0.min(b.winch_tension_n[0]), swing.1.max(b.winch_tension_n[0]));
    }
    let swing = swing.1 - swing.0;
    // Measured: 6e-5 m and 0.5 N of a 1.2 kN swing (3.2e-3 m and 35 N
    // with pieces that ignore the sweep).
    assert!(payload < 3e-4, "payload {payload:e} m from the continuous field");
    assert!(tension < 0.002 * swing, "winch tension {tension} N from the continuous field (swing {swing} N)");
}

/// Regression: with steps going across the ends of the gust pieces, an
/// importer whose accumulated communication time (t += h) ran a hair past a
/// piece's end had the step cut at the end and a sliver step after it, so its
/// run drifted from one at exact times (1.7e-10 m in 30 s here, 1e-8 m
/// within minutes; now 3e-13 m). A step may now reach a hair past the end.
#[test]
fn regression_accumulated_communication_times_take_no_sliver_steps() {
    use tethered_aerostat::params::Method;
    use tethered_aerostat::{Params, Simulator};
    for method in [Method::Rk4, Method::Rk43, Method::Bs32] {
        let mut p = Params::scenario_a();
        p.solver.method = method;
        let (mut exact, mut summed) = (Simulator::new(p.clone()).unwrap(), Simulator::new(p).unwrap());
        // Start far from t = 0, where the sums' rounding is large.
        exact.start_at(300.0);
        summed.start_at(300.0);
        let mut t = 300.0;
        for k in 1..=3000usize {
            exact.advance_to(300.0 + k as f64 * 0.01).unwrap();
            t += 0.01;
            summed.advance_to(t).unwrap();
        }
        let gap = (exact.outputs().payload_m - summed.outputs().payload_m).norm();
        assert!(gap < 1e-11, "{method:?}: {gap:e} m apart after 30 s");
        if method != Method::Rk4 {
            // (RK4 keeps no counts; its gap is the guard.)
            let (a, b) = (exact.solver_stats(), summed.solver_stats());
            assert_eq!(a.steps, b.steps, "{method:?}: {a:?} vs {b:?}");
        }
    }
}
