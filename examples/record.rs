//! Runs a scenario and writes a recording for the 3-D viewer
//! (`src/recording.rs`) at every communication point.
//!
//! ```text
//! cargo run --release --example record -- [OPTIONS] [-o out/run.rec]
//!   --scenario a|b|storm|payout  a, b: the paper's; storm: scenario A at 25 m/s,
//!                                where tether 1 goes slack; payout: scenario A's
//!                                still air, winch 1 paying out fast (slack tether)
//!   --t-end S                    simulated seconds (default 20)
//!   --step S                     communication step (default 0.01)
//!   --no-control                 the winch PID off
//!   --wind-speed M_S             override U_g
//!   --payout J:METRES:START:DUR  ramp winch J (1-based) by METRES from START over DUR s
//!   --precision f32|f64          node positions in the file (default f32)
//!   --no-record                  run and time only, write nothing
//!   --frames-only                compute every frame but write nothing (the cost of the values)
//! ```
//!
//! Prints the CPU time per simulated second, and where it wrote the file.
//! The header and frames come from the library's `recording::header_of` and
//! `recording::frame_of`, which the FMU uses too.

use tethered_aerostat::recording::{self, Precision, Recorder};
use tethered_aerostat::{Params, Simulator};

/// CPU time of this process [s].
fn cpu_s() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: a valid pointer to a timespec.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64
}

struct Ramp {
    winch: usize,
    metres: f64,
    start_s: f64,
    duration_s: f64,
}

impl Ramp {
    fn payout_at(&self, t: f64) -> f64 {
        self.metres * ((t - self.start_s) / self.duration_s).clamp(0.0, 1.0)
    }
}

#[derive(PartialEq)]
enum Mode {
    Record,
    FramesOnly,
    NoRecord,
}

struct Args {
    params: Params,
    title: String,
    t_end: f64,
    step: f64,
    ramp: Option<Ramp>,
    precision: Precision,
    mode: Mode,
    out: String,
}

fn parse_args() -> Result<Args, String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |name: &str| -> Result<Option<String>, String> {
        match args.iter().position(|a| a == name) {
            None => Ok(None),
            Some(i) => args.get(i + 1).cloned().map(Some).ok_or(format!("{name} needs a value")),
        }
    };
    let number = |name: &str| -> Result<Option<f64>, String> {
        value(name)?.map(|v| v.parse::<f64>().map_err(|_| format!("{name}: not a number: {v}"))).transpose()
    };
    let known = ["--scenario", "--t-end", "--step", "--no-control", "--wind-speed", "--payout", "--precision", "--no-record", "--frames-only", "-o"];
    let mut i = 0;
    while i < args.len() {
        let a = &args[i];
        if !known.contains(&a.as_str()) {
            return Err(format!("unknown argument {a}"));
        }
        i += if ["--no-control", "--no-record", "--frames-only"].contains(&a.as_str()) { 1 } else { 2 };
    }
    let scenario = value("--scenario")?.unwrap_or("a".into());
    let mut ramp = None;
    let (mut params, mut title) = match scenario.as_str() {
        "a" => (Params::scenario_a(), "Scenario A".to_string()),
        "b" => (Params::scenario_b(), "Scenario B".to_string()),
        "storm" => {
            let mut p = Params::scenario_a();
            p.wind.speed_m_s = 25.0;
            (p, "Storm: scenario A at 25 m/s".to_string())
        }
        "payout" => {
            let mut p = Params::scenario_a();
            p.wind.speed_m_s = 0.0;
            p.controller.enabled = false;
            // 40 m/s: far past the winch limits' 2 m/s, which would hold it back.
            p.winch.enabled = false;
            ramp = Some(Ramp { winch: 0, metres: 40.0, start_s: 1.0, duration_s: 1.0 });
            (p, "Winch 1 pays out 40 m in 1 s (winch limits off), still air".to_string())
        }
        s => return Err(format!("--scenario: a, b, storm or payout, not {s}")),
    };
    if args.iter().any(|a| a == "--no-control") {
        params.controller.enabled = false;
    }
    if !params.controller.enabled {
        title += ", no control";
    }
    if let Some(u) = number("--wind-speed")? {
        params.wind.speed_m_s = u;
    }
    if let Some(r) = value("--payout")? {
        let f: Vec<&str> = r.split(':').collect();
        let bad = || format!("--payout J:METRES:START:DURATION, not {r}");
        if f.len() != 4 {
            return Err(bad());
        }
        let winch: usize = f[0].parse().map_err(|_| bad())?;
        let [metres, start_s, duration_s] = [f[1], f[2], f[3]].map(|v| v.parse::<f64>().map_err(|_| bad()));
        let (metres, start_s, duration_s) = (metres?, start_s?, duration_s?);
        if winch == 0 || winch > params.geometry.tethers || duration_s.is_nan() || duration_s <= 0.0 {
            return Err(bad());
        }
        ramp = Some(Ramp { winch: winch - 1, metres, start_s, duration_s });
    }
    let t_end = number("--t-end")?.unwrap_or(20.0);
    let step = number("--step")?.unwrap_or(0.01);
    if !(step > 0.0 && t_end > 0.0 && t_end.is_finite()) {
        return Err("--step and --t-end must be positive".into());
    }
    let precision = match value("--precision")?.as_deref() {
        None | Some("f32") => Precision::F32,
        Some("f64") => Precision::F64,
        Some(p) => return Err(format!("--precision f32 or f64, not {p}")),
    };
    let mode = if args.iter().any(|a| a == "--no-record") {
        Mode::NoRecord
    } else if args.iter().any(|a| a == "--frames-only") {
        Mode::FramesOnly
    } else {
        Mode::Record
    };
    let out = value("-o")?.unwrap_or(format!("out/{scenario}.rec"));
    Ok(Args { params, title, t_end, step, ramp, precision, mode, out })
}

fn main() {
    let args = parse_args().unwrap_or_else(|e| {
        eprintln!("record: {e}\nusage: record [--scenario a|b|storm|payout] [--t-end S] [--step S] [--no-control] [--wind-speed M_S] [--payout J:METRES:START:DUR] [--precision f32|f64] [--no-record|--frames-only] [-o PATH]");
        std::process::exit(2);
    });
    let mut sim = Simulator::new(args.params).unwrap_or_else(|e| {
        eprintln!("record: {e}");
        std::process::exit(1);
    });
    let mut recorder = if args.mode == Mode::Record {
        if let Some(dir) = std::path::Path::new(&args.out).parent().filter(|d| !d.as_os_str().is_empty()) {
            let _ = std::fs::create_dir_all(dir);
        }
        Some(Recorder::create(&args.out, &recording::header_of(&sim, &args.title, args.precision)).unwrap_or_else(|e| {
            eprintln!("record: {e}");
            std::process::exit(1);
        }))
    } else {
        None
    };
    let mut buf = recording::FrameBuffers::default();
    let n = (args.t_end / args.step).round() as usize;
    let cpu0 = cpu_s();
    for k in 0..=n {
        let t = k as f64 * args.step;
        if let Some(r) = &args.ramp {
            sim.set_payout(r.winch, r.payout_at(t)).unwrap_or_else(|e| panic!("payout at t = {t}: {e}"));
        }
        if let Err(e) = sim.advance_to(t) {
            eprintln!("record: stopped at t = {:.3} s: {e:?}", sim.time());
            break;
        }
        if args.mode != Mode::NoRecord {
            let o = sim.outputs();
            let frame = recording::frame_of(&sim, &o, &mut buf);
            if let Some(rec) = recorder.as_mut() {
                rec.push_frame(&frame).unwrap_or_else(|e| panic!("{e}"));
            }
        }
    }
    let frames = recorder.as_ref().map_or(0, Recorder::frames);
    if let Some(mut rec) = recorder.take() {
        rec.finish().unwrap_or_else(|e| panic!("{e}"));
    }
    let cpu = cpu_s() - cpu0;
    println!("cpu_ms_per_simulated_s={:.3}", 1e3 * cpu / sim.time().max(1e-9));
    if args.mode == Mode::Record {
        let bytes = std::fs::metadata(&args.out).map_or(0, |m| m.len());
        println!("wrote {frames} frames ({bytes} bytes) to {}", args.out);
    }
}
