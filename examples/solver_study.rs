//! Accuracy against speed of each scheme (RK4 fixed, ROS2, RK4(3)) on scenario A, and cost per
//! simulated second against the number of elements per tether. Writes CSVs
//! to out/solver_study/ (plotted by benches/plot_solver_study.py).
//!
//!   cargo run --release --example solver_study [-- [--quick] [--gusts-only]]
//!
//! Accuracy: the largest payload distance over 60 s from RK4 at 1 ms, read
//! every `COMM` = 0.1 s. Cost: thread CPU time of the advances per simulated
//! second, best of three, with `advance_to` every 0.1 s (not to cap the
//! adaptive steps; the realtime example uses the FMU's usual 10 ms).

use std::io::Write;
use tethered_aerostat::params::Method;
use tethered_aerostat::{Params, Simulator};

const COMM: f64 = 0.1;

fn cpu_s() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: a valid timespec to write into.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Payload track (every COMM), CPU seconds of the advances, and the adaptive
/// scheme's evaluations.
fn run(p: &Params, t_end: f64) -> (Vec<[f64; 3]>, f64, u64) {
    run_gusts(p, t_end, false)
}

/// [`run`], with the gust sums evaluated at every evaluation when `exact`.
fn run_gusts(p: &Params, t_end: f64, exact: bool) -> (Vec<[f64; 3]>, f64, u64) {
    let mut sim = Simulator::new(p.clone()).expect("builds");
    sim.set_exact_gusts(exact);
    let n = (t_end / COMM).round() as usize;
    let mut track = Vec::with_capacity(n);
    let mut cpu = 0.0;
    for k in 1..=n {
        let t0 = cpu_s();
        sim.advance_to(k as f64 * COMM).expect("runs");
        cpu += cpu_s() - t0;
        let o = sim.outputs();
        track.push([o.payload_m.x, o.payload_m.y, o.payload_m.z]);
    }
    (track, cpu, sim.solver_stats().evaluations)
}

fn best_of_three(p: &Params, t_end: f64) -> (Vec<[f64; 3]>, f64, u64) {
    let mut best = run(p, t_end);
    for _ in 0..2 {
        let r = run(p, t_end);
        if r.1 < best.1 {
            best = r;
        }
    }
    best
}

/// The scheme's name in the CSVs and in benches/plot_solver_study.py.
fn short(m: Method) -> &'static str {
    match m {
        Method::Ros2 => "ROS2",
        Method::Rk43 => "RK4(3)",
        Method::Bs32 => "BS3(2)",
        Method::Rk4 => "RK4",
    }
}

fn gap(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    a.iter().zip(b).map(|(p, q)| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()).fold(0.0, f64::max)
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("out/solver_study");
    std::fs::create_dir_all(&dir).expect("out/solver_study");
    if !std::env::args().any(|a| a == "--gusts-only") {
        schemes(&dir, quick);
    }
    gusts(&dir, quick);
    println!("wrote {}", dir.display());
}

fn schemes(dir: &std::path::Path, quick: bool) {
    let t_end = if quick { 20.0 } else { 60.0 };
    let mut f = std::fs::File::create(dir.join("accuracy_speed.csv")).expect("csv");
    writeln!(f, "turbulence,scheme,setting,cpu_ms_per_s,max_payload_error_m,evaluations").unwrap();
    for turbulence in [true, false] {
        let mut base = Params::scenario_a();
        base.turbulence.enabled = turbulence;
        let (reference, ref_cpu, _) = best_of_three(&base, t_end);
        println!("turbulence {turbulence}: RK4 1 ms reference {:.3} ms CPU per simulated s", ref_cpu / t_end * 1e3);
        for h in [1e-3, 2e-3, 5e-3, 1e-2] {
            let mut p = base.clone();
            p.solver.step_s = h;
            let (track, cpu, _) = if h == 1e-3 { (reference.clone(), ref_cpu, 0) } else { best_of_three(&p, t_end) };
            let e = gap(&track, &reference);
            println!("  RK4  h = {:>5.1} ms: {:7.3} ms/s  error {e:.2e} m", h * 1e3, cpu / t_end * 1e3);
            writeln!(f, "{turbulence},RK4,{h},{},{e},{}", cpu / t_end * 1e3, (4.0 * t_end / h).round()).unwrap();
        }
        let tolerances: [(Method, &[f64]); 2] = [(Method::Ros2, &[1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6]), (Method::Rk43, &[1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7])];
        for (method, tols) in tolerances {
            for &tol in tols {
                let mut p = base.clone();
                p.solver.method = method;
                p.solver.tolerance = tol;
                let (track, cpu, evals) = best_of_three(&p, t_end);
                let e = gap(&track, &reference);
                println!("  {} tol = {tol:.0e}: {:7.3} ms/s  error {e:.2e} m  speed-up {:5.1}x", short(method), cpu / t_end * 1e3, ref_cpu / cpu);
                writeln!(f, "{turbulence},{},{tol},{},{e},{evals}", short(method), cpu / t_end * 1e3).unwrap();
            }
        }
    }

    let t_end = 20.0;
    let mut f = std::fs::File::create(dir.join("cost_vs_elements.csv")).expect("csv");
    writeln!(f, "turbulence,elements,scheme,cpu_ms_per_s,max_payload_error_m,evaluations").unwrap();
    let sizes: &[usize] = if quick { &[10, 20, 40] } else { &[10, 20, 40, 80, 160] };
    for turbulence in [false, true] {
        for &n in sizes {
            let mut p = Params::scenario_a();
            p.turbulence.enabled = turbulence;
            p.geometry.tether_elements = n;
            let (reference, ref_cpu, _) = run(&p, t_end);
            writeln!(f, "{turbulence},{n},RK4,{},0,{}", ref_cpu / t_end * 1e3, 4.0 * t_end / 1e-3).unwrap();
            print!("turbulence {turbulence:5}, {n:3} elements per tether: RK4 1 ms {:8.3} ms/s", ref_cpu / t_end * 1e3);
            for method in [Method::Ros2, Method::Rk43] {
                p.solver.method = method;
                let (track, cpu, evals) = run(&p, t_end);
                let e = gap(&track, &reference);
                print!(" | {} {:7.3} ms/s ({:.0} evaluations/s, error {e:.1e} m)", short(method), cpu / t_end * 1e3, evals as f64 / t_end);
                writeln!(f, "{turbulence},{n},{},{},{e},{evals}", short(method), cpu / t_end * 1e3).unwrap();
            }
            println!();
        }
    }
}

/// The price of the gust pieces: each finest interval against the
/// continuous field (the sums evaluated at every evaluation), RK4 at 1 ms,
/// and the adaptive schemes at the default tolerance against that too.
fn gusts(dir: &std::path::Path, quick: bool) {
    let t_end = if quick { 20.0 } else { 60.0 };
    let mut f = std::fs::File::create(dir.join("turbulence_sampling.csv")).expect("csv");
    writeln!(f, "scheme,sample_interval_s,cpu_ms_per_s,max_payload_difference_m").unwrap();
    let p = Params::scenario_a();
    let (exact, cpu_exact, _) = run_gusts(&p, t_end, true);
    println!("continuous gusts, RK4 1 ms: {:7.3} ms/s", cpu_exact / t_end * 1e3);
    writeln!(f, "RK4,0,{},0", cpu_exact / t_end * 1e3).unwrap();
    for method in [Method::Rk4, Method::Ros2, Method::Rk43] {
        // (Longer intervals are shortened to 32 ms at 10 m/s: see Turbulence.)
        for dt in [5e-3, 1e-2, 2e-2, 3e-2] {
            let mut q = p.clone();
            q.solver.method = method;
            q.turbulence.sample_interval_s = dt;
            let (track, cpu, _) = best_of_three(&q, t_end);
            let e = gap(&track, &exact);
            println!("{:>8} gust pieces of {:>4.0} ms: {:7.3} ms/s, payload {e:.2e} m from the continuous field", short(method), dt * 1e3, cpu / t_end * 1e3);
            // The short names: the labels hold commas, which split a CSV field.
            writeln!(f, "{},{dt},{},{e}", short(method), cpu / t_end * 1e3).unwrap();
        }
    }
}
