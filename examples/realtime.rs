//! Real-time factor (simulated seconds per wall second) of scenario A over
//! 60 s, with and without turbulence, for each integrator, driven like an FMU
//! importer: `advance_to` every 10 ms and the outputs read after each step.
//!
//!   cargo run --release --example realtime
//!
//! `--only N [--tolerance X] [--seconds S] [--comm H] [--no-turbulence]
//! [--simd baseline|avx2|avx512] [--outputs full|tensions|kinematics] [--elements N]` runs
//! scenario A once with `solver.method = N` and prints nothing but the payload,
//! its CPU time and the adaptive schemes' work counters: for counting the
//! work, free of the machine's noise, with
//! `valgrind --tool=callgrind target/release/examples/realtime --only N`.

use std::time::Instant;
use tethered_aerostat::fastmath::Simd;
use tethered_aerostat::params::Method;
use tethered_aerostat::sim::{Outputs, Refresh};
use tethered_aerostat::{Params, Simulator};

const T_END: f64 = 60.0;
const COMM_STEP: f64 = 0.01;

/// CPU time of this thread [s]: unlike wall time, not inflated when other
/// processes share the cores.
fn cpu_s() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: a valid timespec to write into.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Wall and CPU seconds for one run.
fn run(p: Params) -> (f64, f64) {
    let mut sim = Simulator::new(p).expect("scenario builds");
    let n = (T_END / COMM_STEP).round() as usize;
    let cpu = cpu_s();
    let wall = Instant::now();
    for k in 1..=n {
        sim.advance_to(k as f64 * COMM_STEP).expect("no divergence");
        std::hint::black_box(sim.outputs());
    }
    (wall.elapsed().as_secs_f64(), cpu_s() - cpu)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    if let Some(m) = arg("--only") {
        let mut p = Params::scenario_a();
        p.solver.method = tethered_aerostat::fmu::variables::method_from_code(m.parse().expect("--only N")).expect("--only 0, 1, 2 or 3");
        if let Some(t) = arg("--tolerance") {
            p.solver.tolerance = t.parse().expect("--tolerance X");
        }
        if args.iter().any(|a| a == "--no-turbulence") {
            p.turbulence.enabled = false;
        }
        if let Some(n) = arg("--elements") {
            p.geometry.tether_elements = n.parse().expect("--elements N (per tether)");
        }
        let seconds: f64 = arg("--seconds").map_or(T_END, |s| s.parse().expect("--seconds S"));
        let comm: f64 = arg("--comm").map_or(COMM_STEP, |s| s.parse().expect("--comm H"));
        let mut sim = Simulator::new(p).expect("scenario builds");
        match arg("--simd").as_deref() {
            None => {}
            Some("baseline") => sim.limit_simd(Simd::Baseline),
            Some("avx2") => sim.limit_simd(Simd::Avx2Fma),
            Some("avx512") => sim.limit_simd(Simd::Avx512),
            Some(s) => panic!("--simd {s}: baseline, avx2 or avx512"),
        }
        // What is read after each step: the whole evaluation (the default),
        // the tensions alone (the FMU's fmi2GetReal of every output), or the kinematics.
        let refresh = match arg("--outputs").as_deref() {
            None | Some("full") => Refresh::Full,
            Some("tensions") => Refresh::Tensions,
            Some("kinematics") => Refresh::Kinematics,
            Some(s) => panic!("--outputs {s}: full, tensions or kinematics"),
        };
        let mut out = Outputs::empty();
        let cpu = cpu_s();
        for k in 1..=(seconds / comm).round() as usize {
            sim.advance_to(k as f64 * comm).expect("no divergence");
            sim.outputs_into(refresh, &mut out);
            std::hint::black_box(&out);
        }
        let cpu = cpu_s() - cpu;
        println!("payload at {seconds} s: {:?}", sim.outputs().payload_m);
        println!("{:.3} ms CPU per simulated s", cpu / seconds * 1e3);
        println!("{:?}", sim.solver_stats());
        return;
    }
    println!("scenario A, {T_END} s, communication step {} ms, one thread", COMM_STEP * 1e3);
    println!("{:<28} {:>11} {:>14} {:>8} {:>13}", "integrator", "turbulence", "ms wall/sim s", "RTF", "ms CPU/sim s");
    for method in Method::ALL {
        for turbulence in [true, false] {
            let mut p = Params::scenario_a();
            p.solver.method = method;
            p.turbulence.enabled = turbulence;
            // Best of three: the machine is shared.
            let runs: Vec<(f64, f64)> = (0..3).map(|_| run(p.clone())).collect();
            let wall = runs.iter().map(|r| r.0).fold(f64::INFINITY, f64::min);
            let cpu = runs.iter().map(|r| r.1).fold(f64::INFINITY, f64::min);
            let on = if turbulence { "on" } else { "off" };
            println!("{:<28} {:>11} {:>14.3} {:>8.0} {:>13.3}", method.label(), on, wall / T_END * 1e3, T_END / wall, cpu / T_END * 1e3);
        }
    }
}
