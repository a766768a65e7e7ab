//! `--cross-check DIR`: the FMU with reference results, in the layout of the
//! FMI cross-check repository (`fmus/2.0/cs/linux64/<tool>/<version>/<model>/`
//! holding `<model>.fmu`, `<model>_ref.csv`, `<model>_in.csv`,
//! `<model>_ref.opt` and a ReadMe), plus `check.py`, which replays the FMU
//! through fmpy and applies the pass/fail rule of the ReadMe.
//!
//! The reference is the model at its start values (scenario A: gusts, PID on)
//! driven by the winch payout ramps of `_in.csv`, integrated with RK4 at
//! [`REF_STEP_S`] (4 × finer than the FMU's default 1 ms), the inputs
//! interpolated linearly and taken at each step's midpoint. It is computed with
//! the crate's `Simulator` and read through the FMU's own variable table, so the
//! columns are exactly what the FMU's outputs of the same names return.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use tethered_aerostat::Simulator;
use tethered_aerostat::fmi2::MODEL_IDENTIFIER;
use tethered_aerostat::fmu::variables::{Variable, Variant};
use tethered_aerostat::params::Params;

/// Start and stop time of the reference [s].
pub const START_S: f64 = 0.0;
/// Stop time [s]: past the wind onset at 5 s and all the payout ramps.
pub const STOP_S: f64 = 20.0;
/// Communication step an importer takes (`StepSize`) [s].
pub const STEP_S: f64 = 1e-3;
/// Spacing of the reference rows [s] (keeps `_ref.csv` under the rules' 1 MB).
pub const OUTPUT_INTERVAL_S: f64 = 0.01;
/// Internal RK4 step of the reference [s].
pub const REF_STEP_S: f64 = 2.5e-4;
/// Pass/fail rule: at every reference time and for every column,
/// |y − y_ref| ≤ `REL_TOL` · (max y_ref − min y_ref) + `ABS_TOL` · (max |y_ref|).
/// Chosen from the measured deviation of the default FMU (RK4 1 ms, inputs
/// held over each 1 ms communication step) from the reference: see the ReadMe.
pub const REL_TOL: f64 = 1e-3;
/// See [`REL_TOL`].
pub const ABS_TOL: f64 = 1e-6;

/// The outputs in `_ref.csv` (the rules ask for at most ten).
pub const COLUMNS: [&str; 10] = [
    "payload.x",
    "payload.y",
    "payload.z",
    "error.focal_plane",
    "error.out_of_plane",
    "winch1.tension",
    "winch2.tension",
    "winch3.tension",
    "winch1.length",
    "leash.tension",
];

/// Winch payout ramps: (time [s], payout of winches 1, 2, 3 [m]), linear in
/// between, held after the last row. Winch 1 pays out 2 m before the wind
/// onset and takes it back in the gusts, winch 2 reels in 1.5 m, winch 3 pays
/// out 1 m; rates 0.5 to 1 m/s.
pub const INPUTS: [(f64, [f64; 3]); 8] = [
    (0.0, [0.0, 0.0, 0.0]),
    (1.0, [0.0, 0.0, 0.0]),
    (3.0, [2.0, 0.0, 0.0]),
    (8.0, [2.0, 0.0, 0.0]),
    (10.0, [2.0, -1.5, 0.0]),
    (12.0, [2.0, -1.5, 0.0]),
    (14.0, [0.0, -1.5, 1.0]),
    (STOP_S, [0.0, -1.5, 1.0]),
];

/// The replay script written into the bundle.
const CHECK_PY: &str = include_str!("check.py");

/// The payouts at time `t`, interpolated linearly in [`INPUTS`].
pub fn payout_at(t: f64) -> [f64; 3] {
    let last = INPUTS[INPUTS.len() - 1];
    if t >= last.0 {
        return last.1;
    }
    let k = INPUTS.iter().rposition(|r| r.0 <= t).unwrap_or(0);
    let ((t0, a), (t1, b)) = (INPUTS[k], INPUTS[k + 1]);
    let s = (t - t0) / (t1 - t0);
    std::array::from_fn(|j| a[j] + s * (b[j] - a[j]))
}

/// The bundle's model folder under `dir`.
pub fn model_dir(dir: &Path) -> PathBuf {
    dir.join("fmus/2.0/cs/linux64")
        .join(env!("CARGO_PKG_NAME"))
        .join(env!("CARGO_PKG_VERSION"))
        .join(MODEL_IDENTIFIER)
}

/// Writes the bundle for the FMU at `fmu` into `dir`; returns the bundle's FMU path.
pub fn write(dir: &Path, fmu: &Path) -> Result<PathBuf, String> {
    let out = model_dir(dir);
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let file = |suffix: &str| out.join(format!("{MODEL_IDENTIFIER}{suffix}"));
    let put = |path: PathBuf, text: String| std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()));
    let bundled = file(".fmu");
    std::fs::copy(fmu, &bundled).map_err(|e| format!("{}: {e}", bundled.display()))?;
    put(file("_in.csv"), inputs_csv())?;
    put(file("_ref.csv"), reference_csv()?)?;
    put(file("_ref.opt"), ref_opt())?;
    put(out.join("ReadMe.md"), readme())?;
    put(out.join("check.py"), CHECK_PY.to_owned())?;
    Ok(bundled)
}

/// `_in.csv`: the ramps' corners (importers interpolate linearly, as the rules say).
fn inputs_csv() -> String {
    let mut s = String::from("\"time\",\"winch1.payout\",\"winch2.payout\",\"winch3.payout\"\n");
    for (t, p) in INPUTS {
        let _ = writeln!(s, "{t:?},{:?},{:?},{:?}", p[0], p[1], p[2]);
    }
    s
}

/// `_ref.opt` (the rules' required elements first; no `SolverType`, which is
/// text and fmpy's reader takes numbers only).
fn ref_opt() -> String {
    format!(
        "StartTime,{START_S:?}\nStopTime,{STOP_S:?}\nStepSize,{STEP_S:?}\nRelTol,{REL_TOL:?}\nAbsTol,{ABS_TOL:?}\n\
         OutputIntervalLength,{OUTPUT_INTERVAL_S:?}\n"
    )
}

/// `_ref.csv`: the well-resolved run, a row every [`OUTPUT_INTERVAL_S`].
fn reference_csv() -> Result<String, String> {
    let probe = Simulator::new(Params::default())?.outputs();
    let getters: Vec<Variable> = COLUMNS
        .iter()
        .map(|name| match Variant::PAPER.table().iter().find(|v| v.name == *name) {
            Some(v) if v.output_value(&probe).is_some() => Ok(*v),
            _ => Err(format!("cross-check column `{name}` is no output of the FMU")),
        })
        .collect::<Result<_, _>>()?;
    let mut params = Params::default();
    params.solver.step_s = REF_STEP_S;
    let mut sim = Simulator::new(params)?;
    let mut s = String::from("\"time\"");
    for name in COLUMNS {
        let _ = write!(s, ",\"{name}\"");
    }
    s.push('\n');
    let per_row = (OUTPUT_INTERVAL_S / REF_STEP_S).round() as usize;
    let rows = ((STOP_S - START_S) / OUTPUT_INTERVAL_S).round() as usize;
    let mut row = |sim: &mut Simulator, t: f64| {
        let o = sim.outputs_with(true);
        let _ = write!(s, "{t:.2}");
        for v in &getters {
            let _ = write!(s, ",{:?}", v.output_value(&o).expect("an output"));
        }
        s.push('\n');
    };
    row(&mut sim, START_S);
    for k in 0..rows {
        for i in 0..per_row {
            let n = k * per_row + i;
            let (t0, t1) = (START_S + n as f64 * REF_STEP_S, START_S + (n + 1) as f64 * REF_STEP_S);
            for (j, p) in payout_at(0.5 * (t0 + t1)).into_iter().enumerate() {
                sim.set_payout(j, p)?;
            }
            sim.advance_to(t1).map_err(|e| format!("reference run: {e:?}"))?;
        }
        row(&mut sim, START_S + (k + 1) as f64 * OUTPUT_INTERVAL_S);
    }
    Ok(s)
}

/// The bundle's ReadMe: what it is, how it was made, the pass/fail rule.
fn readme() -> String {
    let columns = COLUMNS.map(|c| format!("`{c}`")).join(", ");
    format!(
        r#"# {MODEL_IDENTIFIER}: FMI 2.0 co-simulation cross-check bundle

Exported by `{name}` {version} (`cargo run --release --bin build_fmu -- --cross-check DIR`),
laid out as the FMI cross-check repository's `fmus/2.0/cs/linux64/<tool>/<version>/<model>/`.

| file | content |
|---|---|
| `{MODEL_IDENTIFIER}.fmu` | the FMU (binaries/linux64, built against glibc 2.17 when cargo-zigbuild was available) |
| `{MODEL_IDENTIFIER}_in.csv` | inputs `winch1.payout`, `winch2.payout`, `winch3.payout` [m]: ramps, to be interpolated linearly |
| `{MODEL_IDENTIFIER}_ref.csv` | reference outputs every {OUTPUT_INTERVAL_S} s: {columns} |
| `{MODEL_IDENTIFIER}_ref.opt` | StartTime {START_S}, StopTime {STOP_S}, StepSize {STEP_S} (communication step), RelTol, AbsTol |
| `check.py` | replays the FMU with fmpy and applies the rule below (`python check.py [FMU]`) |

## Experiment

All parameters at their start values (the paper's scenario A: still air for 5 s, then 10 m/s
with von Kármán gusts of seed 1; the internal PID on, its correction added to the payout inputs),
the payout inputs from `_in.csv`, from {START_S} s to {STOP_S} s.

## Reference

Computed with RK4 at {REF_STEP_S} s (the FMU's `solver.step` defaults to 1 ms), the inputs
interpolated linearly and taken at each step's midpoint: a run resolved beyond what an
importer at the default settings computes.

## Pass/fail rule

Simulate the FMU at its start values with communication step StepSize = {STEP_S} s, the inputs
of `_in.csv` interpolated linearly (held over each communication step is fine), and compare
at the reference times. The import passes when, for every column y of `_ref.csv` and every
reference time,

    |y − y_ref| ≤ RelTol · (max y_ref − min y_ref) + AbsTol · max |y_ref|

with RelTol = {REL_TOL:e} and AbsTol = {ABS_TOL:e} (the range and magnitude taken over the
whole reference column); otherwise it fails. The bound is per column in its own unit: 1e-3 of
the swing of each signal, plus 1e-6 of its size (so a column that hardly moves, e.g. `payload.z`
near 500 m, is not held to rounding).

Why these numbers (measured when the rule was set, fmpy 0.3.32, x86-64): replayed at its
defaults (RK4 1 ms, inputs held over each 1 ms communication step) the FMU uses at most 52 %
of the bound (`winch2.tension`: 1.85 N of 3.57 N; payload position within 0.11 mm). Almost
all of that is the input hold, not the integration: with each step's input taken at its
midpoint, RK4 at 1 ms stays within 3e-8 m of the reference in payload position, and at
0.25 ms the FMU reproduces the reference to 1e-12 m. So the bound admits any importer that
samples the inputs at StepSize, and rejects one that holds them twice as long (2 ms
communication step: 113 % of the bound), delays them by one step (1 ms: 117 %), or
ignores them.
"#,
        name = env!("CARGO_PKG_NAME"),
        version = env!("CARGO_PKG_VERSION"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn payouts_follow_the_ramps_linearly_and_hold_after_the_last_row() {
        assert_eq!(payout_at(0.5), [0.0, 0.0, 0.0]);
        assert_eq!(payout_at(2.0), [1.0, 0.0, 0.0]);
        assert_eq!(payout_at(9.5), [2.0, -1.125, 0.0]);
        assert_eq!(payout_at(13.0), [1.0, -1.5, 0.5]);
        assert_eq!(payout_at(STOP_S + 5.0), [0.0, -1.5, 1.0]);
    }

    #[test]
    fn every_column_is_an_output_and_the_inputs_span_the_run() {
        for name in COLUMNS {
            let v = Variant::PAPER.table().iter().find(|v| v.name == name).expect(name);
            assert_eq!(v.causality, tethered_aerostat::fmu::variables::Causality::Output, "{name}");
        }
        assert_eq!((INPUTS[0].0, INPUTS[INPUTS.len() - 1].0), (START_S, STOP_S));
        assert!(INPUTS.windows(2).all(|w| w[0].0 < w[1].0));
    }
}
