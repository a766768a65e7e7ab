//! The vectorised AVX2+FMA and AVX-512 paths and the portable baseline
//! compute the same physics: they agree to rounding (the two FMA paths bit
//! for bit), and with the plain libm definitions. (Levels the CPU lacks fall
//! back to the ones it has, so on an old CPU these compare a path with itself.)

use tethered_aerostat::fastmath::{Fused, Plain, Simd};
use tethered_aerostat::forcing::WindClock;
use tethered_aerostat::integrate::stepper::Reached;
use tethered_aerostat::integrate::{OdeSystem, Scheme, Stepper};
use tethered_aerostat::lar;
use tethered_aerostat::params::Params;
use tethered_aerostat::plant::Plant;
use tethered_aerostat::wind::turbulence::GustField;

/// The default antenna, wind on (its gradient wind has run 70 m by t = 12 s),
/// gusts started through the plant's step preparation, displaced from rest
/// so every element stretches, moves and feels drag.
fn windy(simd: Simd) -> (Plant, Vec<f64>) {
    let a = lar::build(&Params::scenario_a()).expect("builds");
    let mut p = a.plant;
    p.simd = simd;
    p.clock = WindClock { active: true, run_m: 70.0, run_t_s: 12.0 };
    let mut y = a.y0.clone();
    for (i, v) in y[..p.model.layout.velocities().end].iter_mut().enumerate() {
        *v += 0.05 * ((i as f64) * 0.37).sin();
    }
    p.prepare_step(12.0, 12.0, &y);
    (p, y)
}

#[test]
fn rhs_fast_and_baseline_agree_to_rounding() {
    let (mut fast, y) = windy(Simd::Avx2Fma);
    let (mut base, _) = windy(Simd::Baseline);
    let mut d1 = vec![0.0; fast.dim()];
    let mut d2 = d1.clone();
    fast.rhs().observe(12.0, &y, &mut d1);
    base.rhs().observe(12.0, &y, &mut d2);
    let scale = d2.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let worst = d1.iter().zip(&d2).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst <= 1e-13 * scale, "paths differ by {worst:e} (scale {scale:e})");
    for (t1, t2) in fast.ws.element_tensions_n().iter().zip(base.ws.element_tensions_n()) {
        assert!((t1 - t2).abs() <= 1e-12 * t2.abs().max(1.0), "tension {t1} vs {t2}");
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
    // The simulator's own stepper: the gusts are renewed ahead of the steps
    // as in a run (the renewal's lead included).
    let run = |simd: Simd| {
        let (mut p, mut y) = windy(simd);
        let mut stepper = Stepper::new(Scheme::Rk4 { step_s: 1e-3 }, p.dim(), 0.05, 1e-6);
        let mut t = 12.0;
        while t < 14.0 - 1e-9 {
            p.clock = WindClock { active: true, run_m: 70.0 + 10.0 * (t - 12.0), run_t_s: t };
            match stepper.advance(simd, &mut p, t, 14.0, &mut y) {
                Reached::Stepped(h) => t += h,
                Reached::Failed(h) => panic!("failed {h} s after {t} s"),
            }
        }
        y
    };
    let (f, b, w) = (run(Simd::Avx2Fma), run(Simd::Baseline), run(Simd::Avx512));
    let worst = f[..3].iter().zip(&b[..3]).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "payload positions differ by {worst:e} m after 2 s");
    // Same operations in the same order, only wider: bit for bit.
    assert!(f.iter().zip(&w).all(|(p, q)| p.to_bits() == q.to_bits()), "AVX2 and AVX-512 paths differ");
}

/// The level a child run of this test binary found, built under the
/// environment's cap: (the simulator's level, what the FMU instance logged).
fn simd_in_child(cap: &str) -> String {
    let out = std::process::Command::new(std::env::current_exe().expect("test binary"))
        .args(["--exact", "simd_switch_child", "--nocapture", "--test-threads=1"])
        .env(tethered_aerostat::fastmath::SIMD_ENV, cap)
        .env("SIMD_SWITCH_CHILD", "1")
        .output()
        .expect("runs");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(out.status.success(), "child failed:\n{text}\n{}", String::from_utf8_lossy(&out.stderr));
    text.lines().find_map(|l| l.split_once("CHILD ").map(|(_, r)| r)).unwrap_or_else(|| panic!("no report:\n{text}")).to_string()
}

/// Run by `simd_switch_is_honoured` in a process of its own (the cap is
/// read from the environment at instantiation); a no-op otherwise.
#[test]
fn simd_switch_child() {
    use std::sync::{Arc, Mutex};
    use tethered_aerostat::fmu::instance::Instance;
    use tethered_aerostat::fmu::variables::Variant;
    use tethered_aerostat::fmu::{Logger, Status};
    if std::env::var_os("SIMD_SWITCH_CHILD").is_none() {
        return;
    }
    struct Keep(Arc<Mutex<Vec<String>>>);
    impl Logger for Keep {
        fn log(&self, _: Status, _: &str, msg: &str) {
            self.0.lock().unwrap().push(msg.to_string());
        }
    }
    let mut p = Params::default();
    p.turbulence.enabled = false;
    let sim = tethered_aerostat::Simulator::new(p).expect("builds");
    let log = Arc::new(Mutex::new(Vec::new()));
    let mut inst = Instance::new(Variant::PAPER, "child", "", Box::new(Keep(log.clone())), true);
    assert_eq!(inst.setup_experiment(0.0, None), Status::Ok);
    assert_eq!(inst.enter_initialization(), Status::Ok);
    assert_eq!(inst.exit_initialization(), Status::Ok);
    let logged = log.lock().unwrap().iter().filter(|m| m.starts_with("SIMD build: ") || m.contains("ignored")).cloned().collect::<Vec<_>>().join(" | ");
    println!("CHILD {} {} {logged}", sim.simd().name(), inst.simulator_mut().expect("built").simd().name());
}

#[test]
fn simd_switch_is_honoured() {
    let cpu = Simd::cpu().name();
    for (cap, want) in [(Simd::Baseline, Simd::Baseline), (Simd::Avx2Fma, Simd::Avx2Fma.usable()), (Simd::Avx512, Simd::cpu())] {
        let (w, c) = (want.name(), cap.name());
        assert_eq!(simd_in_child(c), format!("{w} {w} SIMD build: {w} (CPU: {cpu}; TETHERED_AEROSTAT_SIMD={c})"), "cap {c}");
    }
    // Unknown or empty: no cap, and the FMU says why it took none.
    let got = simd_in_child("sse9");
    assert!(got.starts_with(&format!("{cpu} {cpu} ")) && got.contains("\"sse9\": not one of baseline, avx2, avx512; ignored"), "{got}");
    assert!(simd_in_child("").starts_with(&format!("{cpu} {cpu} SIMD build: {cpu}")));
    assert_eq!(Simd::parse("AVX2"), Some(Simd::Avx2Fma));
    assert_eq!(Simd::parse("avx512f"), Some(Simd::Avx512));
    assert_eq!(Simd::parse("neon"), None);
}
