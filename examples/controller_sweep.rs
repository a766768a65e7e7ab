//! Compares the runtime winch laws (`controller.type`: the paper's PID with
//! the scenario-A gains, the zenith-scheduled PID, the gain-scheduled LQR) on
//! the nonlinear model with gusts (issues 15 part 4, 16 part 4), through the
//! simulator the FMU steps, with the winch limits on (2 m/s, 50 kW, 2 kN
//! minimum tension, anti-windup) unless `--no-limits`. Every run: still air,
//! the 10 m/s wind and its gusts from t = 5 s, 60 s, RK4 at 1 ms, sampled
//! every 10 ms.
//!
//! ```text
//! cargo run --release --example controller_sweep -- [--seeds N] [--t-end S] [--zeniths 0,30,45,60]
//!     [--directions 0,90,180,270] [--types 0,1,2] [--no-limits] [--wind M_S] [-o DIR]
//! ```
//! Prints per zenith and law the worst, median and mean peak focal-plane
//! error, the worst out-of-plane error, the mean RMS errors and the worst
//! peak winch power |T·l̇| (every evaluation, the FMU's `winchN.peak_power`),
//! all from the onset on, and the worst peak focal-plane error and power
//! from 15 s on (the gusts alone, after the onset's transient); writes
//! DIR/controller_sweep.json and .txt.

use std::fmt::Write as _;
use std::path::PathBuf;
use tethered_aerostat::fmu::variables::controller_type_from_code;
use tethered_aerostat::params::{ControllerType, Params};
use tethered_aerostat::sim::Simulator;

#[derive(serde::Serialize, Clone)]
struct Run {
    zenith_deg: f64,
    direction_deg: f64,
    seed: u64,
    controller: String,
    /// The run diverged (the simulator stopped, or the payload went 100 m off).
    diverged: bool,
    peak_focal_m: f64,
    peak_out_of_plane_m: f64,
    rms_focal_m: f64,
    rms_out_of_plane_m: f64,
    peak_power_kw: f64,
    /// From 15 s on (after the onset's transient).
    peak_focal_late_m: f64,
    /// From 15 s on.
    peak_power_late_kw: f64,
}

fn run(p: Params, t_end: f64) -> Result<[f64; 7], String> {
    let mut sim = Simulator::new(p.clone())?;
    let onset = p.wind.onset_s;
    let (mut peak_fp, mut peak_oop, mut s_fp, mut s_oop, mut n, mut peak_pw, mut peak_fp_late, mut peak_pw_late) = (0.0f64, 0.0f64, 0.0, 0.0, 0usize, 0.0f64, 0.0f64, 0.0f64);
    let mut k = 0u32;
    loop {
        k += 1;
        let t = (k as f64 * 0.01).min(t_end);
        if sim.advance_to(t).is_err() {
            return Ok([f64::NAN; 7]);
        }
        let o = sim.outputs_with(false);
        if !o.focal_plane_error_m.is_finite() || o.focal_plane_error_m.hypot(o.out_of_plane_error_m) > 100.0 {
            return Ok([f64::NAN; 7]);
        }
        if t > onset {
            let pw = o.winch_peak_power_kw.iter().copied().fold(0.0, f64::max);
            peak_fp = peak_fp.max(o.focal_plane_error_m);
            peak_oop = peak_oop.max(o.out_of_plane_error_m.abs());
            peak_pw = peak_pw.max(pw);
            s_fp += o.focal_plane_error_m.powi(2);
            s_oop += o.out_of_plane_error_m.powi(2);
            n += 1;
            if t >= 15.0 {
                peak_fp_late = peak_fp_late.max(o.focal_plane_error_m);
                peak_pw_late = peak_pw_late.max(pw);
            }
        }
        if t >= t_end {
            break;
        }
    }
    let n = n.max(1) as f64;
    Ok([peak_fp, peak_oop, (s_fp / n).sqrt(), (s_oop / n).sqrt(), peak_pw, peak_fp_late, peak_pw_late])
}

fn list(s: &str) -> Vec<f64> {
    s.split(',').map(|v| v.trim().parse().expect("a comma-separated list of numbers")).collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 { v[m] } else { 0.5 * (v[m - 1] + v[m]) }
}

fn main() {
    let (mut seeds, mut t_end, mut out) = (5u64, 60.0, PathBuf::from("out/controller_sweep"));
    let (mut zeniths, mut directions) = (vec![0.0, 30.0, 45.0, 60.0], vec![0.0, 90.0, 180.0, 270.0]);
    let mut types = ControllerType::ALL.to_vec();
    let (mut limits, mut wind) = (true, 10.0);
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let mut val = || it.next().unwrap_or_else(|| panic!("{a} needs a value"));
        match a.as_str() {
            "--seeds" => seeds = val().parse().expect("--seeds N"),
            "--t-end" => t_end = val().parse().expect("--t-end S"),
            "--zeniths" => zeniths = list(&val()),
            "--directions" => directions = list(&val()),
            "--types" => types = list(&val()).into_iter().map(|c| controller_type_from_code(c as i32).expect("--types")).collect(),
            "--no-limits" => limits = false,
            "--wind" => wind = val().parse().expect("--wind M_S"),
            "-o" => out = PathBuf::from(val()),
            _ => {
                eprintln!("usage: controller_sweep [--seeds N] [--t-end S] [--zeniths LIST] [--directions LIST] [--types LIST] [--no-limits] [--wind M_S] [-o DIR]");
                std::process::exit(2);
            }
        }
    }
    let mut runs: Vec<Run> = Vec::new();
    for &za in &zeniths {
        for &dir in &directions {
            for seed in 1..=seeds {
                for &kind in &types {
                    let mut p = Params::scenario_a();
                    p.geometry.zenith_deg = za;
                    p.wind.direction_deg = dir;
                    p.wind.speed_m_s = wind;
                    p.turbulence.seed = seed;
                    p.winch.enabled = limits;
                    p.control.kind = kind;
                    let r = run(p, t_end).unwrap_or_else(|e| panic!("zenith {za}, {}: {e}", kind.label()));
                    let diverged = r[0].is_nan();
                    eprintln!("zenith {za:>4} dir {dir:>5} seed {seed} {:>14}: peak focal {:.4} m, out-of-plane {:.4} m, power {:.1} kW ({:.1} after 15 s){}", kind.label(), r[0], r[1], r[4], r[6], if diverged { " DIVERGED" } else { "" });
                    runs.push(Run { zenith_deg: za, direction_deg: dir, seed, controller: kind.label().into(), diverged, peak_focal_m: r[0], peak_out_of_plane_m: r[1], rms_focal_m: r[2], rms_out_of_plane_m: r[3], peak_power_kw: r[4], peak_focal_late_m: r[5], peak_power_late_kw: r[6] });
                }
            }
        }
    }
    let mut s = String::new();
    writeln!(s, "winch limits {}, wind {wind} m/s, {t_end} s, directions {directions:?}, seeds 1-{seeds}", if limits { "on" } else { "off" }).unwrap();
    writeln!(s, "{:>6} {:>14} {:>5} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}", "zenith", "controller", "runs", "worst fp", "median fp", "mean fp", "worst oop", "rms fp", "rms oop", "P [kW]", "fp >15 s", "P >15 s").unwrap();
    for &za in &zeniths {
        for kind in &types {
            let sel: Vec<&Run> = runs.iter().filter(|r| r.zenith_deg == za && r.controller == kind.label()).collect();
            let ok: Vec<&&Run> = sel.iter().filter(|r| !r.diverged).collect();
            let worst = |f: &dyn Fn(&Run) -> f64| ok.iter().map(|r| f(r)).fold(0.0, f64::max);
            let mean = |f: &dyn Fn(&Run) -> f64| ok.iter().map(|r| f(r)).sum::<f64>() / ok.len().max(1) as f64;
            // A diverged run counts as an infinite peak in the median.
            let med = median(sel.iter().map(|r| if r.diverged { f64::INFINITY } else { r.peak_focal_m }).collect());
            let div = sel.len() - ok.len();
            writeln!(
                s,
                "{za:>6} {:>14} {:>5} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>9.1} {:>9.4} {:>9.1}{}",
                kind.label(),
                sel.len(),
                worst(&|r| r.peak_focal_m),
                med,
                mean(&|r| r.peak_focal_m),
                worst(&|r| r.peak_out_of_plane_m),
                mean(&|r| r.rms_focal_m),
                mean(&|r| r.rms_out_of_plane_m),
                worst(&|r| r.peak_power_kw),
                worst(&|r| r.peak_focal_late_m),
                worst(&|r| r.peak_power_late_kw),
                if div > 0 { format!("  ({div} diverged)") } else { String::new() }
            )
            .unwrap();
        }
    }
    print!("{s}");
    std::fs::create_dir_all(&out).expect("output directory");
    std::fs::write(out.join("controller_sweep.json"), serde_json::to_string(&runs).unwrap()).expect("write");
    std::fs::write(out.join("controller_sweep.txt"), &s).expect("write");
}
