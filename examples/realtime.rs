//! Real-time factor (simulated seconds per wall second) of scenario A over
//! 60 s, with and without turbulence, for each integrator, driven like an FMU
//! importer: `advance_to` every 10 ms and the outputs read after each step.
//!
//!   cargo run --release --example realtime

use std::time::Instant;
use tethered_aerostat::params::Method;
use tethered_aerostat::{Params, Simulator};

const T_END: f64 = 60.0;
const COMM_STEP: f64 = 0.01;

/// Wall seconds for one run, and the final payload position.
fn run(p: Params) -> (f64, [f64; 3]) {
    let mut sim = Simulator::new(p).expect("scenario builds");
    let n = (T_END / COMM_STEP).round() as usize;
    let wall = Instant::now();
    let mut last = [0.0; 3];
    for k in 1..=n {
        sim.advance_to(k as f64 * COMM_STEP).expect("no divergence");
        let o = sim.outputs();
        last = [o.payload_m.x, o.payload_m.y, o.payload_m.z];
    }
    (wall.elapsed().as_secs_f64(), last)
}

fn main() {
    println!("scenario A, {T_END} s, communication step {} ms, one thread", COMM_STEP * 1e3);
    println!("{:<28} {:>11} {:>14} {:>10}", "integrator", "turbulence", "ms wall/sim s", "RTF");
    for method in Method::ALL {
        for turbulence in [true, false] {
            let mut p = Params::scenario_a();
            p.solver.method = method;
            p.turbulence.enabled = turbulence;
            // Best of three: the machine is shared.
            let wall = (0..3).map(|_| run(p.clone()).0).fold(f64::INFINITY, f64::min);
            println!("{:<28} {:>11} {:>14.3} {:>10.0}", method.label(), if turbulence { "on" } else { "off" }, wall / T_END * 1e3, T_END / wall);
        }
    }
}
