//! Re-runs the paper's two published cases and draws them the way its
//! Figures 7–10 do: payload motion in and out of the focal plane, and the
//! winch tensions, with the winch PID (solid) and without it (dashed).
//!
//! ```text
//! cargo run --release --example paper_scenarios [-- --out DIR --duration S]
//! ```
//!
//! Scenario A: zenith 0, gains k_d = 2 s, k_p = 5, k_i = 5 1/s.
//! Scenario B: zenith 60°, gains k_d = 4 s, k_p = 1, k_i = 1 1/s.
//! Both: still air for 5 s, then U_g = 10 m/s toward azimuth 0 with gusts.
//!
//! Writes one CSV per run and four SVG figures into DIR (default
//! `out/paper_scenarios`), and prints the peaks next to the paper's values
//! and the real-time factor of every run.

use nalgebra::Vector3;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tethered_aerostat::{Params, Simulator};

/// Output sampling interval [s].
const SAMPLE_S: f64 = 0.01;

/// One output sample.
struct Sample {
    t: f64,
    focal_plane: f64,
    out_of_plane: f64,
    /// In-plane error along the meridian (toward increasing zenith) and along
    /// the azimuth circle [m]; at zenith 0 these are the X and Y components.
    in_plane: [f64; 2],
    tension: Vec<f64>,
    payload: Vector3<f64>,
}

/// One finished simulation.
struct Run {
    scenario: char,
    controlled: bool,
    onset_s: f64,
    samples: Vec<Sample>,
    /// Simulated seconds per wall-clock second.
    real_time_factor: f64,
    /// Set if the run stopped early.
    failure: Option<String>,
}

impl Run {
    fn name(&self) -> String {
        let c = if self.controlled { "controlled" } else { "uncontrolled" };
        format!("scenario_{}_{c}", self.scenario.to_ascii_lowercase())
    }
}

fn main() {
    let (out_dir, duration) = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{e}\nusage: paper_scenarios [--out DIR] [--duration SECONDS]");
            std::process::exit(2);
        }
    };
    std::fs::create_dir_all(&out_dir).unwrap_or_else(|e| panic!("cannot create {}: {e}", out_dir.display()));

    let mut runs = Vec::new();
    for (scenario, params) in [('A', Params::scenario_a()), ('B', Params::scenario_b())] {
        for controlled in [true, false] {
            let mut p = params.clone();
            p.controller.enabled = controlled;
            let run = simulate(scenario, p, controlled, duration);
            let csv = out_dir.join(format!("{}.csv", run.name()));
            std::fs::write(&csv, to_csv(&run)).unwrap_or_else(|e| panic!("cannot write {}: {e}", csv.display()));
            eprintln!("{}: {:.0} s simulated, real-time factor {:.1}", run.name(), run.samples.last().map_or(0.0, |s| s.t), run.real_time_factor);
            runs.push(run);
        }
    }

    for (k, pair) in runs.chunks(2).enumerate() {
        let (ctrl, free) = (&pair[0], &pair[1]);
        let za = if ctrl.scenario == 'A' { 0 } else { 60 };
        let tag = ctrl.scenario.to_ascii_lowercase();
        let motion = out_dir.join(format!("fig{}_scenario_{tag}_motion.svg", 7 + 2 * k));
        let tensions = out_dir.join(format!("fig{}_scenario_{tag}_tensions.svg", 8 + 2 * k));
        plot_motion(&motion, &format!("Payload motion, zenith {za}°, azimuth 0°"), ctrl, free).expect("motion figure");
        plot_tensions(&tensions, &format!("Winch tensions, zenith {za}°, azimuth 0°"), ctrl, free).expect("tension figure");
    }

    print_table(&runs);
    println!("\nwrote CSV and SVG files to {}", out_dir.display());
}

/// `--out DIR` and `--duration S`, both optional.
fn parse_args() -> Result<(PathBuf, f64), String> {
    let mut out = PathBuf::from("out/paper_scenarios");
    let mut duration: f64 = 60.0;
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        let mut value = || args.next().ok_or_else(|| format!("{flag} needs a value"));
        match flag.as_str() {
            "--out" => out = PathBuf::from(value()?),
            "--duration" => {
                let v = value()?;
                duration = v.parse().map_err(|_| format!("--duration: not a number: {v}"))?;
                if !(duration > 0.0 && duration.is_finite()) {
                    return Err(format!("--duration must be a positive number of seconds, got {v}"));
                }
            }
            other => return Err(format!("unknown argument {other}")),
        }
    }
    Ok((out, duration))
}

/// Runs one case from its equilibrium for `duration` seconds, sampling every
/// `SAMPLE_S`. A divergence ends the run early and is reported, not fatal.
fn simulate(scenario: char, params: Params, controlled: bool, duration: f64) -> Run {
    let onset_s = params.wind.onset_s;
    let mut sim = Simulator::new(params).unwrap_or_else(|e| panic!("scenario {scenario}: {e}"));
    let p_d = sim.desired_payload();
    let basis = focal_plane_basis(&p_d);
    let sample = |sim: &mut Simulator| {
        let o = sim.outputs();
        let e = o.payload_m - p_d;
        Sample {
            t: sim.time(),
            focal_plane: o.focal_plane_error_m,
            out_of_plane: o.out_of_plane_error_m,
            in_plane: [e.dot(&basis[0]), e.dot(&basis[1])],
            tension: o.winch_tension_n,
            payload: o.payload_m,
        }
    };

    let steps = (duration / SAMPLE_S).round() as usize;
    let mut samples = Vec::with_capacity(steps + 1);
    samples.push(sample(&mut sim));
    let mut failure = None;
    let wall = Instant::now();
    for k in 1..=steps {
        if let Err(e) = sim.advance_to(k as f64 * SAMPLE_S) {
            failure = Some(e.to_string());
            break;
        }
        samples.push(sample(&mut sim));
    }
    let real_time_factor = sim.time() / wall.elapsed().as_secs_f64();
    Run { scenario, controlled, onset_s, samples, real_time_factor, failure }
}

/// Unit vectors spanning the focal plane at `p_d`: along the meridian
/// (increasing zenith) and along the azimuth circle. At zenith 0 (the
/// meridian is then taken at azimuth 0) they are X and Y.
fn focal_plane_basis(p_d: &Vector3<f64>) -> [Vector3<f64>; 2] {
    let n = p_d.normalize();
    let horizontal = (p_d.x * p_d.x + p_d.y * p_d.y).sqrt();
    let az = if horizontal > 1e-9 * p_d.norm() { p_d.y.atan2(p_d.x) } else { 0.0 };
    let along_azimuth = Vector3::new(-az.sin(), az.cos(), 0.0);
    [along_azimuth.cross(&n), along_azimuth]
}

fn to_csv(run: &Run) -> String {
    let n = run.samples.first().map_or(0, |s| s.tension.len());
    let mut s = String::from("time_s,focal_plane_error_m,out_of_plane_error_m,in_plane_meridional_m,in_plane_azimuthal_m");
    for j in 1..=n {
        write!(s, ",winch{j}_tension_n").unwrap();
    }
    s.push_str(",payload_x_m,payload_y_m,payload_z_m\n");
    for r in &run.samples {
        write!(s, "{:.2},{:.6e},{:.6e},{:.6e},{:.6e}", r.t, r.focal_plane, r.out_of_plane, r.in_plane[0], r.in_plane[1]).unwrap();
        for t in &r.tension {
            write!(s, ",{t:.3}").unwrap();
        }
        writeln!(s, ",{:.6},{:.6},{:.6}", r.payload.x, r.payload.y, r.payload.z).unwrap();
    }
    s
}

/// Largest value of `f` over the samples at or after `from_s`.
fn peak(run: &Run, from_s: f64, f: impl Fn(&Sample) -> f64) -> f64 {
    run.samples.iter().filter(|s| s.t >= from_s).map(f).fold(0.0, f64::max)
}

fn print_table(runs: &[Run]) {
    println!("\nPeaks (focal-plane error after the wind onset; |out-of-plane| and tensions over the whole run)\n");
    let n = runs[0].samples[0].tension.len();
    let mut head = format!("{:<24} {:>10} {:>12} {:>10}", "run", "focal [m]", "|out| [m]", "pre-onset");
    for j in 1..=n {
        write!(head, " {:>11}", format!("T{j} [kN]")).unwrap();
    }
    write!(head, " {:>9}   paper (focal-plane error)", "RT factor").unwrap();
    println!("{head}\n{}", "-".repeat(head.chars().count()));
    for run in runs {
        let paper = match (run.scenario, run.controlled) {
            ('A', false) => "peaks ~1.5 m",
            ('A', true) => "< 5 cm",
            ('B', false) => "much less damped than A",
            ('B', true) => "reduced, less than in A",
            _ => "",
        };
        let mut line = format!(
            "{:<24} {:>10.4} {:>12.4} {:>10.2e}",
            run.name(),
            peak(run, run.onset_s, |s| s.focal_plane),
            peak(run, 0.0, |s| s.out_of_plane.abs()),
            peak(run, 0.0, |s| if s.t < run.onset_s { s.focal_plane.max(s.out_of_plane.abs()) } else { 0.0 }),
        );
        for j in 0..n {
            write!(line, " {:>11.2}", peak(run, 0.0, |s| s.tension[j]) / 1e3).unwrap();
        }
        write!(line, " {:>9.1}   {paper}", run.real_time_factor).unwrap();
        println!("{line}");
        if let Some(f) = &run.failure {
            println!("    !! stopped early: {f}");
        }
    }
    println!("\n'pre-onset' is the largest payload error [m] in still air before the wind starts (equilibrium quietness).");
}

type Res = Result<(), Box<dyn std::error::Error>>;

const CONTROLLED: RGBColor = RGBColor(0, 70, 170);
const UNCONTROLLED: RGBColor = RGBColor(200, 40, 30);

/// A panel: its y-axis label and the quantity it shows.
type Panel = (String, Box<dyn Fn(&Sample) -> f64>);

/// One panel per quantity, stacked: Figures 7 and 9.
fn plot_motion(path: &Path, title: &str, ctrl: &Run, free: &Run) -> Res {
    let panels: Vec<Panel> = vec![
        ("In-plane (focal-plane) error [m]".into(), Box::new(|s| s.focal_plane)),
        ("Out-of-plane error [m]".into(), Box::new(|s| s.out_of_plane)),
    ];
    plot_panels(path, title, &panels, ctrl, free, 1.0)
}

/// One panel per winch, stacked: Figures 8 and 10.
fn plot_tensions(path: &Path, title: &str, ctrl: &Run, free: &Run) -> Res {
    let n = ctrl.samples[0].tension.len();
    let panels: Vec<Panel> = (0..n).map(|j| (format!("Winch {} tension [kN]", j + 1), Box::new(move |s: &Sample| s.tension[j]) as _)).collect();
    plot_panels(path, title, &panels, ctrl, free, 1e-3)
}

/// Draws stacked time-series panels sharing the time axis, each with the
/// controlled run solid and the uncontrolled one dashed; values are multiplied
/// by `scale` (e.g. 1e-3 for N → kN).
fn plot_panels(path: &Path, title: &str, panels: &[Panel], ctrl: &Run, free: &Run, scale: f64) -> Res {
    let height = 80 + 300 * panels.len() as u32;
    let root = SVGBackend::new(path, (1000, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 26))?;
    let t_end = ctrl.samples.last().map_or(1.0, |s| s.t).max(free.samples.last().map_or(1.0, |s| s.t));

    for (area, (label, f)) in root.split_evenly((panels.len(), 1)).iter().zip(panels) {
        let series = |run: &Run| run.samples.iter().map(|s| (s.t, scale * f(s))).collect::<Vec<_>>();
        let (a, b) = (series(ctrl), series(free));
        let (lo, hi) = a.iter().chain(&b).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.1), hi.max(p.1)));
        let pad = ((hi - lo) * 0.08).max(1e-3 * hi.abs().max(1e-3));
        // Extra room on top keeps the legend clear of the curves.
        let y_range = (lo - pad)..(hi + 4.0 * pad);
        let y_fmt = tick_formatter(y_range.end - y_range.start);
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..t_end, y_range)?;
        chart
            .configure_mesh()
            .x_desc("Time [s]")
            .y_desc(label.as_str())
            .x_label_formatter(&|t| format!("{t:.0}"))
            .y_label_formatter(&y_fmt)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        chart
            .draw_series(LineSeries::new(a, CONTROLLED.stroke_width(2)))?
            .label("with control (solid)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], CONTROLLED.stroke_width(2)));
        chart
            .draw_series(DashedLineSeries::new(b, 7, 5, UNCONTROLLED.stroke_width(2)))?
            .label("without control (dashed)")
            .legend(|(x, y)| DashedPathElement::new(vec![(x, y), (x + 24, y)], 7, 5, UNCONTROLLED.stroke_width(2)));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(("sans-serif", 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

/// Tick labels with as many decimals as a tenth of `span` needs, and no "-0".
fn tick_formatter(span: f64) -> impl Fn(&f64) -> String {
    let decimals = (-(span / 10.0).log10().floor()).clamp(0.0, 6.0) as usize;
    move |v| {
        let s = format!("{v:.decimals$}");
        if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') { s.trim_start_matches('-').to_string() } else { s }
    }
}
