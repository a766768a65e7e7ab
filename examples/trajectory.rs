//! Records, or checks against, a reference trajectory of scenario A (RK4, 1 ms,
//! turbulence and control on): payload position and the winch and leash
//! tensions every 0.1 s for 60 s. The speed work changes how the right-hand
//! side is computed, never what: this is how that is checked.
//!
//!   cargo run --release --example trajectory -- --write benches/reference/scenario_a.csv
//!   cargo run --release --example trajectory -- --check benches/reference/scenario_a.csv [--method 1 --tolerance 1e-4]
//!
//! `--comm 0.01` advances every 10 ms instead of every 0.1 s (the rows stay
//! every 0.1 s): the adaptive schemes at a coupling step.
//!
//! `--check` prints the largest payload deviation [m] and the largest relative
//! deviation of every column, and exits non-zero when the relative deviation
//! exceeds `--tol` (default 1e-9).

use tethered_aerostat::{Params, Simulator};

const COLUMNS: &str = "t,payload_x,payload_y,payload_z,winch1_tension,winch2_tension,winch3_tension,leash_tension";

/// The rows every 0.1 s, advancing every `comm` s (0.1 s divided by a whole number).
fn run(p: Params, t_end: f64, comm: f64) -> Vec<[f64; 8]> {
    let wall = std::time::Instant::now();
    let mut sim = Simulator::new(p).expect("scenario builds");
    let n = (t_end / 0.1).round() as usize;
    let per_row = (0.1 / comm).round() as usize;
    let mut rows = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let t = k as f64 * 0.1;
        if k > 0 {
            for j in 1..per_row {
                sim.advance_to((k - 1) as f64 * 0.1 + j as f64 * comm).expect("no divergence");
            }
        }
        sim.advance_to(t).expect("no divergence");
        let o = sim.outputs();
        rows.push([t, o.payload_m.x, o.payload_m.y, o.payload_m.z, o.winch_tension_n[0], o.winch_tension_n[1], o.winch_tension_n[2], o.leash_tension_n]);
    }
    eprintln!("{t_end} s simulated in {:.3} s wall", wall.elapsed().as_secs_f64());
    rows
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    let mut p = Params::scenario_a();
    if let Some(h) = arg("--step") {
        p.solver.step_s = h.parse().expect("--step seconds");
    }
    if let Some(m) = arg("--method") {
        p.solver.method = tethered_aerostat::fmu::variables::method_from_code(m.parse().expect("--method N")).expect("--method 0, 1, 2 or 3");
    }
    if let Some(tol) = arg("--tolerance") {
        p.solver.tolerance = tol.parse().expect("--tolerance X");
    }
    if args.iter().any(|a| a == "--no-drive") {
        p.winch = tethered_aerostat::params::WinchDrive::off();
    }
    if args.iter().any(|a| a == "--no-turbulence") {
        p.turbulence.enabled = false;
    }
    let t_end: f64 = arg("--t-end").map_or(60.0, |s| s.parse().expect("--t-end seconds"));
    let tol: f64 = arg("--tol").map_or(1e-9, |s| s.parse().expect("--tol X"));
    // `--comm 0.01`: advance every 10 ms (a coupling step), rows still every 0.1 s.
    let comm: f64 = arg("--comm").map_or(0.1, |s| s.parse().expect("--comm seconds"));
    let rows = run(p, t_end, comm);
    if let Some(path) = arg("--write") {
        let mut text = String::from(COLUMNS);
        text.push('\n');
        for r in &rows {
            let line: Vec<String> = r.iter().map(|v| format!("{v:?}")).collect();
            text += &line.join(",");
            text.push('\n');
        }
        if let Some(dir) = std::path::Path::new(&path).parent() {
            std::fs::create_dir_all(dir).expect("create the directory");
        }
        std::fs::write(&path, text).expect("write the reference");
        println!("wrote {} rows to {path}", rows.len());
    } else if let Some(path) = arg("--check") {
        let text = std::fs::read_to_string(&path).expect("read the reference");
        let reference: Vec<Vec<f64>> = text.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
        assert_eq!(reference.len(), rows.len(), "the reference has another length");
        let mut max_rel = [0.0f64; 8];
        let mut max_payload_m = 0.0f64;
        let mut identical = true;
        for (r, q) in rows.iter().zip(&reference) {
            let d = ((r[1] - q[1]).powi(2) + (r[2] - q[2]).powi(2) + (r[3] - q[3]).powi(2)).sqrt();
            max_payload_m = max_payload_m.max(d);
            for c in 1..8 {
                identical &= r[c].to_bits() == q[c].to_bits();
                // Relative to the column's scale, so that a coordinate passing
                // through zero is fair; at least 1 mm (or 1 mN), so that a
                // coordinate that stays at zero (payload y in still air) is too.
                let scale = reference.iter().map(|row| row[c].abs()).fold(0.0, f64::max).max(1e-3);
                max_rel[c] = max_rel[c].max((r[c] - q[c]).abs() / scale);
            }
        }
        let names: Vec<&str> = COLUMNS.split(',').collect();
        println!("bit-identical: {identical}");
        println!("max payload deviation: {max_payload_m:.3e} m");
        for c in 1..8 {
            println!("  {:<16} max relative deviation {:.3e}", names[c], max_rel[c]);
        }
        let worst = max_rel[1..].iter().cloned().fold(0.0, f64::max);
        if worst > tol {
            eprintln!("FAIL: relative deviation {worst:.3e} > {tol:.1e}");
            std::process::exit(1);
        }
    } else {
        eprintln!("usage: trajectory --write PATH | --check PATH [--method N] [--step S] [--tolerance X] [--no-turbulence] [--tol X] [--t-end S]");
        std::process::exit(2);
    }
}
