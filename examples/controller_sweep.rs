//! Compares three winch controllers on the nonlinear model with gusts
//! (issue 16, part 4): the paper's PID with the scenario-A gains everywhere,
//! a PID whose gains are scheduled over zenith (linearly from scenario A's
//! at 0° to scenario B's at 60°), and the LQR-designed multivariable PID of
//! `linear::lqr::design` (designed at each zenith and wind direction for the
//! steady 10 m/s wind). Every run: still air, the 10 m/s wind and its
//! gusts from t = 5 s, 60 s, RK4 at 1 ms; the law is applied in this
//! example at every step on the open-loop plant (the FMU's internal
//! controller is off), the same way for all three.
//!
//! ```text
//! cargo run --release --example controller_sweep -- [--seeds N] [--t-end S] [-o DIR]
//!     [--w-position M --w-velocity M_S --w-integral M_S --w-correction M] [--only-lqr]
//! ```
//! Prints per zenith and controller the worst and mean peak focal-plane
//! error, the worst out-of-plane error, the RMS errors and the peak winch
//! power |T·l̇| (over 10 ms), all from the onset on, and the worst peak
//! focal-plane error and power from 15 s on (the gusts alone, after the
//! onset's transient), and writes DIR/controller_sweep.json.
//! No winch rate or power limits are modelled here.

use nalgebra::Vector3;
use std::fmt::Write as _;
use std::path::PathBuf;
use tethered_aerostat::forcing::WindClock;
use tethered_aerostat::integrate::stepper::Reached;
use tethered_aerostat::integrate::{Scheme, Stepper};
use tethered_aerostat::lar::{self, PAYLOAD};
use tethered_aerostat::linear::{self, lqr, modes};
use tethered_aerostat::params::{Controller, Params};

#[derive(serde::Serialize, Clone)]
struct Run {
    zenith_deg: f64,
    direction_deg: f64,
    seed: u64,
    controller: String,
    diverged: bool,
    peak_focal_m: f64,
    peak_out_of_plane_m: f64,
    rms_focal_m: f64,
    rms_out_of_plane_m: f64,
    peak_power_w: f64,
    /// Peak power from 15 s on (after the onset's transient).
    peak_power_late_w: f64,
    /// Peak focal-plane error from 15 s on.
    peak_focal_late_m: f64,
}

fn scheduled(za: f64) -> Controller {
    let (a, b) = (Params::scenario_a().controller, Params::scenario_b().controller);
    let s = (za / 60.0).clamp(0.0, 1.0);
    Controller { enabled: true, feed_forward: true, kp: a.kp + (b.kp - a.kp) * s, ki: a.ki + (b.ki - a.ki) * s, kd: a.kd + (b.kd - a.kd) * s }
}

fn run(p: &Params, g: &lqr::WinchGains, t_end: f64) -> Result<[f64; 7], String> {
    let antenna = lar::build(p)?;
    let mut plant = antenna.plant;
    plant.controller.enabled = false;
    let mut y = antenna.y0;
    let model = plant.model.clone();
    let nw = model.winches.len();
    let pd = Vector3::from(p.geometry.desired_payload_position());
    let normal = pd.normalize();
    let mut stepper = Stepper::new(Scheme::Rk4 { step_s: 1e-3 }, y.len(), 0.05, 1e-6);
    stepper.begin(0.0, 1.0, None);
    plant.ws.begin();
    let simd = plant.simd;
    let mut integral = vec![0.0; nw];
    let (mut t, mut run_m) = (0.0, 0.0);
    let onset = p.wind.onset_s;
    let (mut peak_fp, mut peak_oop, mut s_fp, mut s_oop, mut samples, mut peak_pw): (f64, f64, f64, f64, usize, f64) = (0.0, 0.0, 0.0, 0.0, 0, 0.0);
    let mut peak_late: f64 = 0.0;
    let mut peak_fp_late: f64 = 0.0;
    let mut last_len = plant.payout_m.clone();
    let mut scratch = vec![0.0; y.len()];
    let (mut e, mut ed) = (vec![0.0; nw], vec![0.0; nw]);
    let mut k = 0usize;
    while t < t_end - 1e-9 {
        let (pp, v) = (model.layout.position(&y, PAYLOAD), model.layout.velocity(&y, PAYLOAD));
        for (j, w) in model.winches.iter().enumerate() {
            let d = pp - w.position;
            let l = d.norm();
            e[j] = (pd - w.position).norm() - l;
            ed[j] = -d.dot(&v) / l;
        }
        for j in 0..nw {
            let c: f64 = (0..nw).map(|c| g.kp[(j, c)] * e[c] + g.kd[(j, c)] * ed[c] + g.ki[(j, c)] * integral[c]).sum();
            plant.payout_m[j] = c;
        }
        let active = t >= onset - 1e-12;
        plant.clock = WindClock { active, run_m, run_t_s: t };
        let stop = if !active && onset < t_end { onset.min(t + 1e-3) } else { (t + 1e-3).min(t_end) };
        let h = match stepper.advance(simd, &mut plant, t, stop, &mut y) {
            Reached::Stepped(h) => h,
            Reached::Failed(_) => return Err("step failed".into()),
        };
        for j in 0..nw {
            integral[j] += e[j] * h;
        }
        if active {
            run_m += p.wind.speed_m_s * h;
        }
        t += h;
        k += 1;
        let q = model.layout.position(&y, PAYLOAD);
        if !q.iter().all(|c| c.is_finite()) || (q - pd).norm() > 100.0 {
            return Ok([f64::NAN; 7]);
        }
        if k.is_multiple_of(10) {
            let err = q - pd;
            let oop = err.dot(&normal);
            let fp = (err - normal * oop).norm();
            if t > onset {
                peak_fp = peak_fp.max(fp);
                if t >= 15.0 {
                    peak_fp_late = peak_fp_late.max(fp);
                }
                peak_oop = peak_oop.max(oop.abs());
                s_fp += fp * fp;
                s_oop += oop * oop;
                samples += 1;
                plant.clock = WindClock { active: true, run_m, run_t_s: t };
                plant.rhs().evaluate(t, &y, &mut scratch);
                let tens = plant.ws.element_tensions_n();
                for (j, w) in model.winches.iter().enumerate() {
                    let rate = (plant.payout_m[j] - last_len[j]) / 0.01;
                    let pw = (tens[model.cable_first_element[w.cable]] * rate).abs();
                    peak_pw = peak_pw.max(pw);
                    if t >= 15.0 {
                        peak_late = peak_late.max(pw);
                    }
                }
            }
            last_len.clone_from(&plant.payout_m);
        }
    }
    let n = samples.max(1) as f64;
    Ok([peak_fp, peak_oop, (s_fp / n).sqrt(), (s_oop / n).sqrt(), peak_pw, peak_late, peak_fp_late])
}

fn main() {
    let mut seeds = 5u64;
    let mut t_end = 60.0;
    let mut out = PathBuf::from("out/controller_sweep");
    let mut w = lqr::Weights::default();
    let mut only_lqr = false;
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--seeds" => seeds = it.next().and_then(|v| v.parse().ok()).expect("--seeds N"),
            "--t-end" => t_end = it.next().and_then(|v| v.parse().ok()).expect("--t-end S"),
            "-o" => out = PathBuf::from(it.next().expect("-o DIR")),
            "--w-position" => w.position_m = it.next().and_then(|v| v.parse().ok()).expect("--w-position M"),
            "--w-velocity" => w.velocity_m_s = it.next().and_then(|v| v.parse().ok()).expect("--w-velocity M_S"),
            "--w-integral" => w.integral_m_s = it.next().and_then(|v| v.parse().ok()).expect("--w-integral M_S"),
            "--w-correction" => w.correction_m = it.next().and_then(|v| v.parse().ok()).expect("--w-correction M"),
            "--only-lqr" => only_lqr = true,
            _ => {
                eprintln!("usage: controller_sweep [--seeds N] [--t-end S] [-o DIR]");
                std::process::exit(2);
            }
        }
    }
    let mut runs: Vec<Run> = Vec::new();
    for &za in &[0.0, 30.0, 45.0, 60.0] {
        for &dir in &[0.0, 90.0, 180.0, 270.0] {
            let mut p = Params::scenario_a();
            p.geometry.zenith_deg = za;
            p.wind.direction_deg = dir;
            // The LQR design at this zenith and wind direction (steady 10 m/s).
            let mut design_p = p.clone();
            design_p.turbulence.enabled = false;
            let (mut plant, y, open) = linear::lar_open_loop_at_hold(&design_p).expect("held point");
            let mass = modes::node_masses(&mut plant, &y);
            let (lqr_gains, _) = lqr::design(&open, &plant.model, &mass, &w).expect("LQR design");
            let nw = plant.model.winches.len();
            let controllers = [
                ("PID A".to_string(), lqr::WinchGains::independent(&Params::scenario_a().controller, nw)),
                ("PID scheduled".to_string(), lqr::WinchGains::independent(&scheduled(za), nw)),
                ("LQR".to_string(), lqr_gains),
            ];
            for seed in 1..=seeds {
                p.turbulence.seed = seed;
                for (name, g) in controllers.iter().filter(|(n, _)| !only_lqr || n == "LQR") {
                    let r = run(&p, g, t_end).expect("run");
                    let diverged = r[0].is_nan();
                    eprintln!("zenith {za:>4} dir {dir:>5} seed {seed} {name:>14}: peak focal {:.4} m, out-of-plane {:.4} m, power {:.1} kW ({:.1} after 15 s){}", r[0], r[1], r[4] / 1e3, r[5] / 1e3, if diverged { " DIVERGED" } else { "" });
                    runs.push(Run { zenith_deg: za, direction_deg: dir, seed, controller: name.clone(), diverged, peak_focal_m: r[0], peak_out_of_plane_m: r[1], rms_focal_m: r[2], rms_out_of_plane_m: r[3], peak_power_w: r[4], peak_power_late_w: r[5], peak_focal_late_m: r[6] });
                }
            }
        }
    }
    let mut s = String::new();
    writeln!(s, "{:>6} {:>14} {:>6} {:>12} {:>12} {:>12} {:>10} {:>10} {:>11} {:>11} {:>11}", "zenith", "controller", "runs", "worst fp [m]", "mean fp [m]", "worst oop", "rms fp", "rms oop", "peak P [kW]", "fp >15s [m]", "P >15s [kW]").unwrap();
    for &za in &[0.0, 30.0, 45.0, 60.0] {
        for name in ["PID A", "PID scheduled", "LQR"] {
            let sel: Vec<&Run> = runs.iter().filter(|r| r.zenith_deg == za && r.controller == name).collect();
            if sel.is_empty() {
                continue;
            }
            let ok: Vec<&&Run> = sel.iter().filter(|r| !r.diverged).collect();
            let worst = |f: &dyn Fn(&Run) -> f64| ok.iter().map(|r| f(r)).fold(0.0, f64::max);
            let mean = |f: &dyn Fn(&Run) -> f64| ok.iter().map(|r| f(r)).sum::<f64>() / ok.len().max(1) as f64;
            let div = sel.len() - ok.len();
            writeln!(
                s,
                "{za:>6} {name:>14} {:>6} {:>12.4} {:>12.4} {:>12.4} {:>10.4} {:>10.4} {:>11.1} {:>11.4} {:>11.1}{}",
                sel.len(),
                worst(&|r| r.peak_focal_m),
                mean(&|r| r.peak_focal_m),
                worst(&|r| r.peak_out_of_plane_m),
                mean(&|r| r.rms_focal_m),
                mean(&|r| r.rms_out_of_plane_m),
                worst(&|r| r.peak_power_w) / 1e3,
                worst(&|r| r.peak_focal_late_m),
                worst(&|r| r.peak_power_late_w) / 1e3,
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
