//! Soak tests (issue 13, part 4), through the exported C symbols:
//! instantiate → initialise → step → free cycles with resident memory flat,
//! eight threads with an instance each bit-identical to a lone run, and a
//! simulated day of scenario A on the adaptive RK4(3) with no NaN, no growth of
//! memory or FMU-state size, and the gust field's variance still right.
//!
//! The full-length ones are `#[ignore]`d (minutes; see tests/soak.sh):
//! `cargo test --release --test soak -- --ignored`. Every test here holds one
//! lock, so the resident-memory readings of one are not disturbed by another.

mod fmi2_driver;

use fmi2_driver::{Fmu, output_vrs};
use std::sync::Mutex;
use tethered_aerostat as _;

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// Resident set size of this process [bytes] (Linux /proc/self/statm).
fn rss_bytes() -> usize {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm (Linux)");
    let pages: usize = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * unsafe { libc::sysconf(libc::_SC_PAGESIZE) } as usize
}

const MIB: usize = 1 << 20;
/// Resident memory may grow by at most this much after the warm-up, over any
/// number of cycles: a leak of one instance per cycle (a simulator is ~100 kB)
/// would pass it within 40 cycles, a leak of 40 bytes per cycle within
/// 100 000.
const CYCLE_RSS_BOUND: usize = 4 * MIB;

/// One full life of an instance: instantiate, initialise (equilibrium solve),
/// two 10 ms steps, read the outputs, free.
fn cycle(outputs: &[u32]) {
    let f = Fmu::new("cycle");
    f.init();
    assert_eq!(f.step(0.0, 0.01), 0);
    assert_eq!(f.step(0.01, 0.01), 0);
    assert!(f.reals(outputs).iter().all(|x| x.is_finite()));
}

/// Runs `n` cycles after `warmup` and returns (RSS after warm-up, peak RSS
/// sampled every `n/20` cycles, final RSS).
fn cycles(warmup: usize, n: usize) -> (usize, usize, usize) {
    let outputs = output_vrs();
    for _ in 0..warmup {
        cycle(&outputs);
    }
    let base = rss_bytes();
    let mut peak = base;
    for k in 0..n {
        cycle(&outputs);
        if k % (n / 20).max(1) == 0 {
            peak = peak.max(rss_bytes());
        }
    }
    let last = rss_bytes();
    println!("{n} cycles: RSS after {warmup} warm-up cycles {:.2} MiB, peak {:.2} MiB, final {:.2} MiB", base as f64 / MIB as f64, peak as f64 / MIB as f64, last as f64 / MIB as f64);
    (base, peak.max(last), last)
}

#[test]
fn long_instance_cycles_keep_resident_memory_flat() {
    let _g = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let (base, peak, _) = cycles(200, 2_000);
    assert!(peak <= base + CYCLE_RSS_BOUND, "RSS grew from {base} to {peak} bytes over 2000 cycles");
}

#[test]
#[ignore = "soak: 100 000 cycles, minutes; tests/soak.sh"]
fn soak_100k_instance_cycles_keep_resident_memory_flat() {
    let _g = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let (base, peak, _) = cycles(1_000, 100_000);
    assert!(peak <= base + CYCLE_RSS_BOUND, "RSS grew from {base} to {peak} bytes over 100 000 cycles");
}

/// Scenario A (the defaults) for `seconds` at a 10 ms communication step: the
/// bits of every output after every step.
fn scenario_a_bits(name: &str, seconds: f64) -> Vec<Vec<u64>> {
    let outputs = output_vrs();
    let f = Fmu::new(name);
    f.init();
    let n = (seconds / 0.01).round() as usize;
    let mut t = 0.0;
    (0..n)
        .map(|k| {
            assert_eq!(f.step(t, 0.01), 0, "step {k} at t = {t}");
            t += 0.01;
            f.reals(&outputs).iter().map(|x| x.to_bits()).collect()
        })
        .collect()
}

#[test]
fn long_eight_threads_each_with_an_instance_match_a_lone_run_bit_for_bit() {
    let _g = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let lone = scenario_a_bits("lone", 60.0);
    assert_eq!(lone.len(), 6000);
    let runs: Vec<Vec<Vec<u64>>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..8).map(|k| s.spawn(move || scenario_a_bits(&format!("thread{k}"), 60.0))).collect();
        handles.into_iter().map(|h| h.join().expect("a stepping thread panicked")).collect()
    });
    for (k, run) in runs.iter().enumerate() {
        if let Some(step) = run.iter().zip(&lone).position(|(a, b)| a != b) {
            panic!("thread {k} differs from the lone run first at step {step} (t = {} s)", (step + 1) as f64 * 0.01);
        }
    }
    // The run is not trivially constant: the wind comes on at 5 s.
    assert_ne!(lone[100], lone[5999]);
}

/// What a long adaptive run saw.
struct LongRun {
    /// RSS after the settling time, and the peak after it [bytes].
    rss_after_first_hour: usize,
    rss_peak: usize,
    /// Serialised FMU-state sizes after the settling time, their peak after it, and at the end [bytes].
    state_size_first_hour: usize,
    state_size_max: usize,
    state_size_end: usize,
}

/// Scenario A on RK4(3) (solver.method = 2) for `seconds`, advancing 1 s per
/// fmi2DoStep, every output finite after every step; memory and state size are
/// read every 10 simulated minutes, the reference after `settle` seconds.
fn scenario_a_adaptive(seconds: usize, settle: usize) -> LongRun {
    let outputs = output_vrs();
    let f = Fmu::new("day");
    f.set_integer("solver.method", 2);
    f.init();
    let (mut rss_first, mut rss_peak, mut size_first, mut size_max) = (0, 0, 0, 0);
    for k in 0..seconds {
        let t = k as f64;
        assert_eq!(f.step(t, 1.0), 0, "fmi2DoStep at t = {t}");
        let y = f.reals(&outputs);
        assert!(y.iter().all(|x| x.is_finite()), "non-finite output at t = {}: {y:?}", t + 1.0);
        if (k + 1) % 600 == 0 {
            let (rss, size) = (rss_bytes(), f.state_size());
            if k + 1 == settle {
                (rss_first, size_first) = (rss, size);
            }
            if k + 1 >= settle {
                rss_peak = rss_peak.max(rss);
                size_max = size_max.max(size);
            }
        }
    }
    LongRun { rss_after_first_hour: rss_first, rss_peak, state_size_first_hour: size_first, state_size_max: size_max, state_size_end: f.state_size() }
}

/// Sample variances of gust/U at the payload, sampled every second from the
/// onset (5 s) on, over `seconds` of scenario A on RK4(3). The frozen field
/// is read where the simulation uses it (the cubic pieces at the node), so
/// this sees a drift of the pieces, the travel or the phases over a long run.
fn payload_gust_variance(seconds: usize) -> [f64; 3] {
    let mut p = tethered_aerostat::Params::default();
    p.solver.method = tethered_aerostat::params::Method::Rk43;
    let mut sim = tethered_aerostat::Simulator::new(p).expect("scenario A builds");
    let (mut sum, mut sum2, mut n) = ([0.0; 3], [0.0; 3], 0.0);
    for k in 6..=seconds {
        sim.advance_to(k as f64).expect("scenario A on RK4(3) does not diverge");
        let g = sim.gust_over_u(tethered_aerostat::lar::PAYLOAD);
        for c in 0..3 {
            sum[c] += g[c];
            sum2[c] += g[c] * g[c];
        }
        n += 1.0;
    }
    std::array::from_fn(|c| sum2[c] / n - (sum[c] / n).powi(2))
}

/// (σ/U)² of u, v, w at the payload (500 m) from the notes' laws: σ_u/U = 0.1
/// at and above 300 m, σ_v = σ_w = σ_u there.
const GUST_VARIANCE_OVER_U2_AT_500_M: f64 = 0.1 * 0.1;

#[test]
#[ignore = "soak: one simulated day, minutes; tests/soak.sh"]
fn soak_one_day_of_scenario_a_adaptive_stays_finite_flat_and_gusty() {
    let _g = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let day = 86_400;
    let r = scenario_a_adaptive(day, 3_600);
    println!(
        "one day: RSS after 1 h {:.2} MiB, peak after {:.2} MiB; FMU state after 1 h {} B, max {} B, end {} B",
        r.rss_after_first_hour as f64 / MIB as f64,
        r.rss_peak as f64 / MIB as f64,
        r.state_size_first_hour,
        r.state_size_max,
        r.state_size_end
    );
    assert!(r.rss_peak <= r.rss_after_first_hour + MIB, "RSS grew from {} to {} bytes after the first hour", r.rss_after_first_hour, r.rss_peak);
    // The JSON state's numbers vary in length: allow 1 % (the state is ~10 kB).
    assert!(r.state_size_max as f64 <= r.state_size_first_hour as f64 * 1.01, "FMU state grew from {} to {} bytes", r.state_size_first_hour, r.state_size_max);
    let var = payload_gust_variance(day);
    println!("gust/U variance over the day at the payload: {var:?} (notes' law {GUST_VARIANCE_OVER_U2_AT_500_M})");
    for (c, name) in ["u", "v", "w"].iter().enumerate() {
        let ratio = var[c] / GUST_VARIANCE_OVER_U2_AT_500_M;
        assert!((ratio - 1.0).abs() < 0.05, "{name}: gust variance over the day {} is {ratio} of the law's", var[c]);
    }
}

/// The CI-sized day: 30 simulated minutes with the same memory and state-size
/// checks after the first 10 (the variance needs the day: the longest wave is
/// 40 km of travel).
#[test]
fn long_half_an_hour_of_scenario_a_adaptive_stays_finite_and_flat() {
    let _g = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let r = scenario_a_adaptive(1_800, 600);
    assert!(r.rss_peak <= r.rss_after_first_hour + MIB, "RSS grew from {} to {} bytes after the first 10 minutes", r.rss_after_first_hour, r.rss_peak);
    assert!(r.state_size_max as f64 <= r.state_size_first_hour as f64 * 1.01, "FMU state grew from {} to {} bytes", r.state_size_first_hour, r.state_size_max);
}
