//! The vectorised AVX2+FMA and AVX-512 paths and the portable baseline
//! compute the same physics: they agree to rounding (the two FMA paths bit
//! for bit), and with the plain libm definitions. (Levels the CPU lacks fall
//! back to the ones it has, so on an old CPU these compare a path with itself.)

use tethered_aerostat::fastmath::{Fused, Plain, Simd};
use tethered_aerostat::integrate::{Integrator, OdeSystem, Rk4};
use tethered_aerostat::lar;
use tethered_aerostat::params::Params;
use tethered_aerostat::wind::turbulence::GustField;

/// The default antenna, wind on, gusts sampled, displaced from rest so every
/// element stretches, moves and feels drag.
fn windy(simd: Simd) -> (lar::Antenna, Vec<f64>) {
    let mut a = lar::build(&Params::scenario_a()).expect("builds");
    a.system.simd = simd;
    a.system.wind_active = true;
    let mut y = a.y0.clone();
    let np = 3 * a.system.n_free;
    for (i, v) in y[..2 * np].iter_mut().enumerate() {
        *v += 0.05 * ((i as f64) * 0.37).sin();
    }
    (a.system.wind_run_m, a.system.wind_run_t_s) = (70.0, 12.0);
    a.system.renew_gusts(12.0, &y, 0.0, 1e-12);
    (a, y)
}

#[test]
fn rhs_fast_and_baseline_agree_to_rounding() {
    let (mut fast, y) = windy(Simd::Avx2Fma);
    let (mut base, _) = windy(Simd::Baseline);
    let mut d1 = vec![0.0; fast.system.dim()];
    let mut d2 = d1.clone();
    fast.system.observe(12.0, &y, &mut d1);
    base.system.observe(12.0, &y, &mut d2);
    let scale = d2.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let worst = d1.iter().zip(&d2).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst <= 1e-13 * scale, "paths differ by {worst:e} (scale {scale:e})");
    for (c1, c2) in fast.system.cables.iter().zip(&base.system.cables) {
        for (t1, t2) in c1.tension_n.iter().zip(&c2.tension_n) {
            assert!((t1 - t2).abs() <= 1e-12 * t2.abs().max(1.0), "tension {t1} vs {t2}");
        }
    }
}

#[test]
fn gusts_fast_baseline_and_libm_agree() {
    let f = GustField::new(7, 500.0);
    let mut worst: f64 = 0.0;
    for k in 0..2000 {
        let (x, h, travel) = (-300.0 + 0.61 * k as f64, 2.0 + (k % 600) as f64, 0.1 * k as f64 * 10.0);
        // Fused outside an FMA build rounds as the FMA build does (slowly).
        let (a, b, c) = (f.sums_with::<Fused>(x, h, travel), f.sums_with::<Plain>(x, h, travel), f.gust_over_u_libm(x, h, travel));
        for i in 0..3 {
            worst = worst.max((a[i] - b[i]).abs()).max((b[i] - c[i]).abs());
        }
    }
    // The gusts are O(0.1); the phases reach ~10⁴ rad, whose ulp (2e-12 rad,
    // rounded with or without FMA) times the amplitudes bounds the difference.
    assert!(worst < 1e-13, "gust paths differ by {worst:e}");
}

#[test]
fn trajectories_of_both_paths_agree() {
    let run = |simd: Simd| {
        let (mut a, mut y) = windy(simd);
        let mut rk = Rk4::new(a.system.dim());
        for k in 0..2000 {
            let t = 12.0 + k as f64 * 1e-3;
            if t >= a.system.gust_pieces.next_event_s() - 1e-12 {
                (a.system.wind_run_m, a.system.wind_run_t_s) = (70.0 + 10.0 * (t - 12.0), t);
                a.system.renew_gusts(t, &y, 0.0, 1e-12);
            }
            rk.step(&mut a.system, t, 1e-3, &mut y);
        }
        y
    };
    let (f, b, w) = (run(Simd::Avx2Fma), run(Simd::Baseline), run(Simd::Avx512));
    let worst = f[..3].iter().zip(&b[..3]).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "payload positions differ by {worst:e} m after 2 s");
    // Same operations in the same order, only wider: bit for bit.
    assert!(f.iter().zip(&w).all(|(p, q)| p.to_bits() == q.to_bits()), "AVX2 and AVX-512 paths differ");
}
