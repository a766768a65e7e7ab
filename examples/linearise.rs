//! Linearises the LAR at an operating point and writes A, B, C, D (JSON), its
//! modes (JSON) and a text report; or sweeps zenith and wind and writes the
//! modes of every point (for `examples/linear_plots.py`).
//!
//! ```text
//! cargo run --release --example linearise -- [--zenith DEG] [--azimuth DEG] [--wind M_S]
//!     [--direction DEG] [--pid on|off] [--kp K --ki K --kd K | --paper-gains] [--remesh] [--max-hz F] [-o DIR]
//! cargo run --release --example linearise -- --lqr [--wind M_S] [--w-position M --w-velocity M_S
//!     --w-integral M_S --w-correction M] [-o DIR]
//! cargo run --release --example linearise -- --sweep [-o DIR]
//! ```
//! Single point: `DIR/linear.json` (matrices, names, operating point),
//! `DIR/modes.json`, `DIR/report.txt`. Sweep: `DIR/sweep.json`, and the
//! stability boundary (wind speeds at which a tracked mode's damping
//! crosses zero) in `DIR/sweep_report.txt`.

use std::fmt::Write as _;
use std::path::PathBuf;
use tethered_aerostat::Params;
use nalgebra::DMatrix;
use tethered_aerostat::linear::{self, FdSteps, lqr, modes};

struct Args {
    params: Params,
    max_hz: f64,
    out: PathBuf,
    sweep: bool,
    lqr: bool,
    weights: lqr::Weights,
}

fn parse() -> Result<Args, String> {
    let mut p = Params::default();
    p.turbulence.enabled = false;
    p.wind.speed_m_s = 0.0;
    p.controller.enabled = false;
    let (mut max_hz, mut out, mut sweep, mut lqr_study) = (2.0, PathBuf::from("out/linear"), false, false);
    let mut weights = lqr::Weights::default();
    let mut paper_gains = false;
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let mut val = || -> Result<f64, String> { it.next().ok_or(format!("{a} needs a value"))?.parse::<f64>().map_err(|e| format!("{a}: {e}")) };
        match a.as_str() {
            "--zenith" => p.geometry.zenith_deg = val()?,
            "--azimuth" => p.geometry.azimuth_deg = val()?,
            "--wind" => p.wind.speed_m_s = val()?,
            "--direction" => p.wind.direction_deg = val()?,
            "--kp" => p.controller.kp = val()?,
            "--ki" => p.controller.ki = val()?,
            "--kd" => p.controller.kd = val()?,
            "--max-hz" => max_hz = val()?,
            "--pid" => p.controller.enabled = it.next().as_deref() == Some("on"),
            "--paper-gains" => paper_gains = true,
            "--remesh" => p.geometry.tether_remesh = true,
            "-o" => out = PathBuf::from(it.next().ok_or("-o needs a directory")?),
            "--sweep" => sweep = true,
            "--lqr" => lqr_study = true,
            "--w-position" => weights.position_m = val()?,
            "--w-velocity" => weights.velocity_m_s = val()?,
            "--w-integral" => weights.integral_m_s = val()?,
            "--w-correction" => weights.correction_m = val()?,
            _ => return Err(format!("unknown argument {a}")),
        }
    }
    if paper_gains {
        // Scenario A's gains at zenith 0, scenario B's otherwise (the paper's).
        let on = p.controller.enabled;
        p.controller = if p.geometry.zenith_deg == 0.0 { Params::scenario_a().controller } else { Params::scenario_b().controller };
        p.controller.enabled = on;
    }
    Ok(Args { params: p, max_hz, out, sweep, lqr: lqr_study, weights })
}

/// Linearisation and modes at `p`.
fn analyse(p: &Params, max_hz: f64) -> Result<(linear::StateSpace, modes::Modes), String> {
    let (mut plant, y, _) = linear::lar_operating_point(p).map_err(|e| e.to_string())?;
    let steps = FdSteps::for_model(&plant.model);
    let ss = linear::linearise(&mut plant, &y, &steps).map_err(|e| e.to_string())?;
    let mass = modes::node_masses(&mut plant, &y);
    let (groups, of) = linear::lar_groups(p, &plant.model);
    let m = modes::modes(&ss, &plant.model, &mass, &groups, &of, 2.0 * std::f64::consts::PI * max_hz).map_err(|e| e.to_string())?;
    Ok((ss, m))
}

fn table(m: &modes::Modes) -> String {
    let mut s = String::new();
    writeln!(s, "{:>3} {:>10} {:>9} {:>9} {:>9} {:>17}  description (group axis (kinetic-energy share))", "#", "f [Hz]", "T [s]", "zeta", "Re [1/s]", "payload th/ph/n").unwrap();
    for (k, md) in m.modes.iter().enumerate() {
        let period = if md.frequency_hz > 0.0 { 1.0 / md.frequency_hz } else { f64::INFINITY };
        let pa = md.measured_amplitude;
        writeln!(s, "{:>3} {:>10.5} {:>9.3} {:>9.5} {:>9.5} {:>5.2} {:>5.2} {:>5.2}  {}", k + 1, md.frequency_hz, period, md.damping_ratio, md.re, pa[0], pa[1], pa[2], md.description).unwrap();
    }
    s
}

fn single(a: &Args) -> Result<(), String> {
    let p = &a.params;
    let (ss, m) = analyse(p, a.max_hz)?;
    std::fs::create_dir_all(&a.out).map_err(|e| e.to_string())?;
    std::fs::write(a.out.join("linear.json"), serde_json::to_string(&ss).unwrap()).map_err(|e| e.to_string())?;
    std::fs::write(a.out.join("modes.json"), serde_json::to_string(&m).unwrap()).map_err(|e| e.to_string())?;
    let mut r = String::new();
    writeln!(r, "LAR linearised: zenith {} deg, azimuth {} deg, steady wind {} m/s toward {} deg, PID {}", p.geometry.zenith_deg, p.geometry.azimuth_deg, p.wind.speed_m_s, p.wind.direction_deg,
        if p.controller.enabled { format!("on (kp {}, ki {} 1/s, kd {} s)", p.controller.kp, p.controller.ki, p.controller.kd) } else { "off".into() }).unwrap();
    writeln!(r, "states {}, inputs {} (payouts, m), outputs {} (payload x y z m, winch tensions N); equilibrium residual {:.2e}", ss.a.nrows(), ss.b.ncols(), ss.c.nrows(), ss.residual).unwrap();
    writeln!(r, "payload at ({:.4}, {:.4}, {:.4}) m, tensions {:?} N", ss.z0[0], ss.z0[1], ss.z0[2], ss.z0[3..].iter().map(|t| t.round()).collect::<Vec<_>>()).unwrap();
    let max_re = m.eigenvalues.iter().map(|l| l[0]).fold(f64::NEG_INFINITY, f64::max);
    writeln!(r, "largest Re(eigenvalue) {max_re:.3e} 1/s; steady-state gain (m/m, N/m of payout), D - C A^-1 B:").unwrap();
    if let Some(inv) = ss.a.clone().lu().try_inverse() {
        let g = &ss.d - &ss.c * inv * &ss.b;
        for (i, name) in ss.output_names.iter().enumerate() {
            writeln!(r, "  {name:>10}: {}", g.row(i).iter().map(|v| format!("{v:>12.4}")).collect::<String>()).unwrap();
        }
    } else {
        writeln!(r, "  (A singular: a free integrator or rigid-body mode)").unwrap();
    }
    writeln!(r, "\nmodes up to {} Hz:", a.max_hz).unwrap();
    r.push_str(&table(&m));
    std::fs::write(a.out.join("report.txt"), &r).map_err(|e| e.to_string())?;
    print!("{r}");
    Ok(())
}

#[derive(serde::Serialize)]
struct Point {
    zenith_deg: f64,
    wind_m_s: f64,
    /// "off", "A" (k_p 5, k_i 5, k_d 2) or "B" (k_p 1, k_i 1, k_d 4).
    controller: &'static str,
    modes: Vec<Slim>,
    max_re: f64,
}

/// A mode without its shape, for the sweep's file.
#[derive(serde::Serialize)]
struct Slim {
    re: f64,
    im: f64,
    frequency_hz: f64,
    damping_ratio: f64,
    payload_amplitude: [f64; 3],
    description: String,
}

/// Tracks follow a mode from the still-air point by its shape.
struct Tracked {
    zenith_deg: f64,
    wind_m_s: f64,
    controller: &'static str,
    modes: Vec<modes::Mode>,
    max_re: f64,
}

fn sweep(a: &Args) -> Result<(), String> {
    let mut points = Vec::new();
    let mut r = String::new();
    for ctl in ["off", "A", "B"] {
        for &za in &[0.0, 15.0, 30.0, 45.0, 60.0] {
            let mut track: Vec<Tracked> = Vec::new();
            // Finer at low wind, where the drag's damping grows fastest.
            let winds: Vec<f64> = [0.0, 0.25, 0.5, 0.75, 1.0, 1.5].into_iter().chain((2..=20).map(f64::from)).collect();
            for &k in &winds {
                let mut p = a.params.clone();
                p.geometry.zenith_deg = za;
                p.wind.speed_m_s = k;
                p.controller = if ctl == "B" { Params::scenario_b().controller } else { Params::scenario_a().controller };
                p.controller.enabled = ctl != "off";
                let (_, m) = analyse(&p, a.max_hz)?;
                let max_re = m.eigenvalues.iter().map(|l| l[0]).fold(f64::NEG_INFINITY, f64::max);
                eprintln!("zenith {za:>4} wind {k:>2} controller {ctl}: {} modes, max Re {max_re:.4e}", m.modes.len());
                track.push(Tracked { zenith_deg: za, wind_m_s: k, controller: ctl, modes: m.modes, max_re });
            }
            // Follow each mode of the still-air point by its shape (MAC) and
            // report where its damping changes sign (|ζ| below 1e-5 is an
            // undamped mode's rounding, not a sign).
            let sign = |z: f64| if z > 1e-5 { 1 } else if z < -1e-5 { -1 } else { 0 };
            writeln!(r, "zenith {za} deg, PID {}:", match ctl { "off" => "off", "A" => "scenario-A gains (kp 5, ki 5, kd 2)", _ => "scenario-B gains (kp 1, ki 1, kd 4)" }).unwrap();
            for (k0, m0) in track[0].modes.iter().enumerate() {
                let mut cur = m0.clone();
                let mut crossings = Vec::new();
                for w in 1..track.len() {
                    let best = track[w].modes.iter().max_by(|x, y| modes::mac(&cur, x).total_cmp(&modes::mac(&cur, y)));
                    let Some(next) = best.cloned() else { break };
                    let (s0, s1) = (sign(cur.damping_ratio), sign(next.damping_ratio));
                    if s0 * s1 < 0 || (s0 == 0 && s1 < 0 && w > 1) {
                        let (z0, z1) = (cur.damping_ratio, next.damping_ratio);
                        let (u0, u1) = (track[w - 1].wind_m_s, track[w].wind_m_s);
                        let u = u0 + (u1 - u0) * z0 / (z0 - z1);
                        crossings.push(format!("{} at {u:.2} m/s", if z1 < 0.0 { "unstable" } else { "stable" }));
                    }
                    cur = next;
                }
                if !crossings.is_empty() || sign(m0.damping_ratio) < 0 {
                    writeln!(r, "  mode {} ({:.4} Hz, zeta {:.4} in still air; {}): {}", k0 + 1, m0.frequency_hz, m0.damping_ratio, m0.description, crossings.join(", ")).unwrap();
                }
            }
            let unstable: Vec<String> = track.iter().filter(|p| p.max_re > 1e-5).map(|p| format!("{}", p.wind_m_s)).collect();
            writeln!(r, "  wind speeds [m/s] with an eigenvalue Re > 1e-5 1/s: {}", if unstable.is_empty() { "none".into() } else { unstable.join(" ") }).unwrap();
            points.extend(track.into_iter().map(|t| Point {
                zenith_deg: t.zenith_deg,
                wind_m_s: t.wind_m_s,
                controller: t.controller,
                max_re: t.max_re,
                modes: t
                    .modes
                    .into_iter()
                    .map(|m| Slim { re: m.re, im: m.im, frequency_hz: m.frequency_hz, damping_ratio: m.damping_ratio, payload_amplitude: m.measured_amplitude, description: m.description })
                    .collect(),
            }));
        }
    }
    std::fs::create_dir_all(&a.out).map_err(|e| e.to_string())?;
    std::fs::write(a.out.join("sweep.json"), serde_json::to_string(&points).unwrap()).map_err(|e| e.to_string())?;
    std::fs::write(a.out.join("sweep_report.txt"), &r).map_err(|e| e.to_string())?;
    print!("{r}");
    Ok(())
}

/// Response of the closed loop (A, E) to a unit step of the steady wind
/// speed over 60 s (exact discretisation every 0.05 s): the peaks of the
/// payload's in-plane and out-of-plane deviation [m per m/s], of each
/// winch's length correction rate [m/s per m/s] and of T₀·|l̇| [W per m/s].
fn wind_step(a: &DMatrix<f64>, e: &DMatrix<f64>, model: &tethered_aerostat::model::Model, g: &lqr::WinchGains, z0: &[f64], normal: [f64; 3]) -> [f64; 4] {
    let nw = model.winches.len();
    let nf = model.n_free();
    let dt = 0.05;
    let d = lqr::distance_jacobian(model, &{
        let mut y = vec![0.0; model.dim()];
        for k in 0..3 {
            y[model.layout.position_index(model.measured_node, k)] = z0[k];
        }
        y
    });
    let mn = model.measured_node;
    let pidx: Vec<usize> = (0..3).map(|k| model.layout.position_index(mn, k)).collect();
    let vidx: Vec<usize> = (0..3).map(|k| model.layout.velocity_index(mn, k)).collect();
    let correction = |x: &nalgebra::DVector<f64>| -> DMatrix<f64> {
        let dp = DMatrix::from_fn(3, 1, |k, _| x[pidx[k]]);
        let dv = DMatrix::from_fn(3, 1, |k, _| x[vidx[k]]);
        let err = -(&d * dp);
        let rate = -(&d * dv);
        let integ = DMatrix::from_fn(nw, 1, |j, _| x[6 * nf + j]);
        &g.kp * err + &g.kd * rate + &g.ki * integ
    };
    let mut prev = correction(&nalgebra::DVector::zeros(a.nrows()));
    let mut peaks = [0.0_f64; 4];
    for x in linear::step_response(a, e, dt, 1200) {
        let dp = [x[pidx[0]], x[pidx[1]], x[pidx[2]]];
        let out = dp[0] * normal[0] + dp[1] * normal[1] + dp[2] * normal[2];
        let inplane = ((dp[0] - out * normal[0]).powi(2) + (dp[1] - out * normal[1]).powi(2) + (dp[2] - out * normal[2]).powi(2)).sqrt();
        let c = correction(&x);
        for j in 0..nw {
            let rate = (c[j] - prev[j]) / dt;
            peaks[2] = peaks[2].max(rate.abs());
            peaks[3] = peaks[3].max(z0[3 + j] * rate.abs());
        }
        prev = c;
        peaks[0] = peaks[0].max(inplane);
        peaks[1] = peaks[1].max(out.abs());
    }
    peaks
}

/// Least damping ratio of the oscillatory modes of `a` below 0.5 Hz (the
/// payload's, the aerostat's and the tethers' first string modes), and the
/// largest real part of all.
fn least_damping(a: &DMatrix<f64>) -> Result<(f64, f64), String> {
    let ev = modes::eigenvalues(a).map_err(|e| e.to_string())?;
    let slow: Vec<_> = ev.iter().filter(|l| l.norm() < std::f64::consts::PI && l.norm() > 1e-9).collect();
    let zmin = slow.iter().filter(|l| l.im > 1e-9).map(|l| -l.re / l.norm()).fold(f64::INFINITY, f64::min);
    let remax = ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    Ok((zmin, remax))
}

fn lqr_study(a: &Args) -> Result<(), String> {
    let mut r = String::new();
    writeln!(r, "LQR-designed multivariable PID vs the paper's PID, steady wind {} m/s; weights {:?}", a.params.wind.speed_m_s, a.weights).unwrap();
    writeln!(r, "response to a +1 m/s step of the steady wind (linear, 60 s): peaks per m/s of in-plane and out-of-plane payload deviation, length-correction rate, T0*|rate|").unwrap();
    writeln!(r, "{:>6} {:>10} {:>9} {:>11} {:>10} {:>10} {:>10} {:>10}", "zenith", "controller", "zeta<0.5Hz", "max Re", "in-plane", "out-plane", "rate", "T0*rate").unwrap();
    for &za in &[0.0, 30.0, 45.0, 60.0] {
        let mut p = a.params.clone();
        p.geometry.zenith_deg = za;
        let (mut plant, y, open) = linear::lar_open_loop_at_hold(&p).map_err(|e| e.to_string())?;
        let mass = modes::node_masses(&mut plant, &y);
        let model = plant.model.clone();
        let (gains, design) = lqr::design(&open, &model, &mass, &a.weights).map_err(|e| e.to_string())?;
        let nw = model.winches.len();
        let normal = {
            let d = p.geometry.desired_payload_position();
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            [d[0] / n, d[1] / n, d[2] / n]
        };
        for (name, g) in [
            ("PID A", lqr::WinchGains::independent(&Params::scenario_a().controller, nw)),
            ("PID B", lqr::WinchGains::independent(&Params::scenario_b().controller, nw)),
            ("LQR", gains.clone()),
        ] {
            let (acl, ecl) = lqr::closed_loop(&open, &model, &g).map_err(|e| e.to_string())?;
            let (zmin, remax) = least_damping(&acl)?;
            let pk = if remax < 0.0 { wind_step(&acl, &ecl, &model, &g, &open.z0, normal) } else { [f64::NAN; 4] };
            writeln!(r, "{za:>6} {name:>10} {zmin:>9.4} {remax:>11.3e} {:>10.4} {:>10.4} {:>10.4} {:>10.0}", pk[0], pk[1], pk[2], pk[3]).unwrap();
        }
        writeln!(r, "  LQR design: Riccati residual {:.1e}, {} iterations; gains (rows: winch; columns: distance error to winch k)", design.residual, design.iterations).unwrap();
        for (nm, m) in [("kp", &gains.kp), ("ki [1/s]", &gains.ki), ("kd [s]", &gains.kd)] {
            for j in 0..nw {
                writeln!(r, "    {:>9} {}", if j == 0 { nm } else { "" }, m.row(j).iter().map(|v| format!("{v:>9.3}")).collect::<String>()).unwrap();
            }
        }
    }
    print!("{r}");
    std::fs::create_dir_all(&a.out).map_err(|e| e.to_string())?;
    std::fs::write(a.out.join("lqr_report.txt"), &r).map_err(|e| e.to_string())?;
    // The gain schedule over zenith (every 5°) for this wind, for a runtime
    // controller to interpolate.
    let mut schedule = Vec::new();
    for k in 0..=12 {
        let mut p = a.params.clone();
        p.geometry.zenith_deg = 5.0 * k as f64;
        let (mut plant, y, open) = linear::lar_open_loop_at_hold(&p).map_err(|e| e.to_string())?;
        let mass = modes::node_masses(&mut plant, &y);
        let (g, d) = lqr::design(&open, &plant.model, &mass, &a.weights).map_err(|e| e.to_string())?;
        let rows = |m: &DMatrix<f64>| (0..m.nrows()).map(|i| m.row(i).iter().copied().collect::<Vec<f64>>()).collect::<Vec<_>>();
        schedule.push(serde_json::json!({
            "zenith_deg": p.geometry.zenith_deg, "wind_m_s": p.wind.speed_m_s, "direction_deg": p.wind.direction_deg,
            "kp": rows(&g.kp), "ki_1_s": rows(&g.ki), "kd_s": rows(&g.kd), "riccati_residual": d.residual,
        }));
    }
    std::fs::write(a.out.join("lqr_gains.json"), serde_json::to_string_pretty(&schedule).unwrap()).map_err(|e| e.to_string())?;
    eprintln!("wrote {}/lqr_report.txt and lqr_gains.json (gains every 5 deg of zenith)", a.out.display());
    Ok(())
}

fn main() {
    let result = parse().and_then(|a| if a.sweep { sweep(&a) } else if a.lqr { lqr_study(&a) } else { single(&a) });
    if let Err(e) = result {
        eprintln!("linearise: {e}");
        std::process::exit(1);
    }
}
