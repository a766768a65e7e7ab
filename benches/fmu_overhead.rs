//! The FMU's own overhead per fmi2DoStep at a 10 ms communication step: one
//! step through the exported C functions (fmi2DoStep, then fmi2GetReal of
//! every output, as an importer reads them) against the same step through
//! `Simulator::advance_to` and `outputs` directly. Scenario A from t = 10 s
//! (after the wind onset), both sides stepping in lockstep.
//!
//!   cargo bench --bench fmu_overhead   (FMU_OVERHEAD_DETAIL=1: also the parts)
//!
//! The importer here accumulates its time (t += h), drifting off the k·h
//! grid by ~1e-12 relative, as many do: the step must not cost more for it
//! (the two sides' states then differ by ~1e-11 relative after minutes).

use criterion::{Criterion, criterion_group, criterion_main};
use std::ffi::{CString, c_int, c_void};
use std::hint::black_box;
use tethered_aerostat::fmi2::export::*;
use tethered_aerostat::fmi2::types::*;
use tethered_aerostat::fmu::Instance;
use tethered_aerostat::fmu::variables::{Causality, Variant};
use tethered_aerostat::{Params, Simulator};

const T0: f64 = 10.0;
const H: f64 = 0.01;

/// A logger that drops everything (declared without the C varargs, which
/// Rust cannot define; the FMU only ever passes the five named arguments
/// here, as the test harness argues).
unsafe extern "C" fn quiet(_env: Fmi2ComponentEnvironment, _name: Fmi2String, _status: c_int, _cat: Fmi2String, _msg: Fmi2String) {}

fn callbacks() -> Fmi2CallbackFunctions {
    let f: unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, c_int, Fmi2String, Fmi2String) = quiet;
    Fmi2CallbackFunctions {
        // SAFETY: ABI-compatible for the calls the FMU makes (named arguments only).
        logger: Some(unsafe {
            std::mem::transmute::<
                unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, c_int, Fmi2String, Fmi2String),
                unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, Fmi2Status, Fmi2String, Fmi2String, ...),
            >(f)
        }),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut::<c_void>(),
    }
}

/// The FMU side: an instance of scenario A at `T0` and its output references.
struct Fmu {
    inst: Fmi2Component,
    t: f64,
    outputs: Vec<Fmi2ValueReference>,
    values: Vec<f64>,
}

impl Fmu {
    fn new() -> Self {
        let outputs: Vec<Fmi2ValueReference> =
            Variant::PAPER.table().iter().enumerate().filter(|(_, v)| v.causality == Causality::Output).map(|(i, _)| i as Fmi2ValueReference).collect();
        let (name, guid, res) = (CString::new("bench").unwrap(), CString::new(Variant::PAPER.guid()).unwrap(), CString::new("").unwrap());
        let cb = callbacks();
        // SAFETY: valid strings and callbacks, as the FMI standard requires.
        let inst = unsafe { fmi2Instantiate(name.as_ptr(), Fmi2Type::CoSimulation as c_int, guid.as_ptr(), res.as_ptr(), &cb, 0, 0) };
        assert!(!inst.is_null());
        // SAFETY (here and below): a live instance from fmi2Instantiate.
        unsafe {
            assert_eq!(fmi2SetupExperiment(inst, 0, 0.0, 0.0, 0, 0.0), Fmi2Status::Ok);
            assert_eq!(fmi2EnterInitializationMode(inst), Fmi2Status::Ok);
            assert_eq!(fmi2ExitInitializationMode(inst), Fmi2Status::Ok);
        }
        let mut f = Fmu { inst, t: 0.0, values: vec![0.0; outputs.len()], outputs };
        while f.t < T0 - 1e-9 {
            f.step();
        }
        f
    }

    /// The instance's own simulator, no FMI call: the advance `fmi2DoStep`
    /// makes; returns when it is done.
    fn advance_direct(&mut self) -> std::time::Instant {
        // SAFETY: a component this library returned from fmi2Instantiate is its Instance.
        let inst = unsafe { &mut *(self.inst as *mut Instance) };
        inst.simulator_mut().expect("built at initialisation").advance_to(self.t + H).expect("runs");
        self.t += H;
        std::time::Instant::now()
    }

    /// The instance's own simulator's outputs, as `fmi2GetReal` of every output makes them.
    fn read_direct(&mut self) {
        // SAFETY: as in `advance_direct`.
        let inst = unsafe { &mut *(self.inst as *mut Instance) };
        black_box(inst.simulator_mut().expect("built at initialisation").outputs());
    }

    /// `fmi2DoStep`; returns when it is done.
    fn advance(&mut self) -> std::time::Instant {
        assert_eq!(unsafe { fmi2DoStep(self.inst, self.t, H, 1) }, Fmi2Status::Ok);
        // Accumulated, as many importers do (it drifts off the k·H grid).
        self.t += H;
        std::time::Instant::now()
    }

    /// `fmi2GetReal` of every output.
    fn read(&mut self) {
        // SAFETY: arrays of the given length.
        assert_eq!(unsafe { fmi2GetReal(self.inst, self.outputs.as_ptr(), self.outputs.len(), self.values.as_mut_ptr()) }, Fmi2Status::Ok);
        black_box(&self.values);
    }

    /// One communication step and a read of every output.
    fn step(&mut self) {
        self.advance();
        self.read();
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: freed once, here.
        unsafe { fmi2FreeInstance(self.inst) };
    }
}

fn bench(c: &mut Criterion) {
    // The simulator and the FMU step in lockstep through the same states (the
    // same model, parameters and steps; apart only by the rounding of the
    // importer's accumulated time, ~1e-11 relative); each benchmark times one
    // side only, so the difference is the FMU layer's overhead alone.
    let mut g = c.benchmark_group("do_step_10ms");
    let (mut sim, mut fmu, mut k) = (Simulator::new(Params::scenario_a()).expect("builds"), Fmu::new(), 0u64);
    sim.advance_to(T0).expect("runs");
    let step_sim = |sim: &mut Simulator, k: &mut u64| {
        *k += 1;
        sim.advance_to(T0 + *k as f64 * H).expect("runs");
        black_box(sim.outputs());
    };
    g.bench_function("simulator", |b| {
        b.iter_custom(|iters| {
            let mut d = std::time::Duration::ZERO;
            for _ in 0..iters {
                let t0 = std::time::Instant::now();
                step_sim(&mut sim, &mut k);
                d += t0.elapsed();
                fmu.step();
            }
            d
        })
    });
    g.bench_function("fmi2_functions", |b| {
        b.iter_custom(|iters| {
            let mut d = std::time::Duration::ZERO;
            for _ in 0..iters {
                step_sim(&mut sim, &mut k);
                let t0 = std::time::Instant::now();
                fmu.step();
                d += t0.elapsed();
            }
            d
        })
    });
    g.finish();
    // The same difference without criterion's separate sampling periods: per
    // step, time both sides back to back and keep the median of the gaps.
    // (Two instances' gap also moves with when the gust renewals fall; the
    // same-memory figure below is the layer's own.)
    let mut gaps = Vec::with_capacity(3000);
    let mut sims = Vec::with_capacity(3000);
    for _ in 0..3000 {
        let t0 = std::time::Instant::now();
        step_sim(&mut sim, &mut k);
        let t1 = std::time::Instant::now();
        fmu.step();
        let t2 = std::time::Instant::now();
        sims.push((t1 - t0).as_secs_f64());
        gaps.push((t2 - t1).as_secs_f64() - (t1 - t0).as_secs_f64());
    }
    if std::env::var_os("FMU_OVERHEAD_DETAIL").is_some() {
        let (mut a, mut b, mut c2, mut d) = (vec![], vec![], vec![], vec![]);
        for _ in 0..2000 {
            let t0 = std::time::Instant::now();
            k += 1;
            sim.advance_to(T0 + k as f64 * H).expect("runs");
            let t1 = std::time::Instant::now();
            black_box(sim.outputs());
            let t2 = std::time::Instant::now();
            assert_eq!(unsafe { fmi2DoStep(fmu.inst, fmu.t, H, 1) }, Fmi2Status::Ok);
            fmu.t += H;
            let t3 = std::time::Instant::now();
            // SAFETY: arrays of the given length.
            assert_eq!(unsafe { fmi2GetReal(fmu.inst, fmu.outputs.as_ptr(), fmu.outputs.len(), fmu.values.as_mut_ptr()) }, Fmi2Status::Ok);
            let t4 = std::time::Instant::now();
            a.push((t1 - t0).as_secs_f64());
            b.push((t2 - t1).as_secs_f64());
            c2.push((t3 - t2).as_secs_f64());
            d.push((t4 - t3).as_secs_f64());
        }
        for v in [&mut a, &mut b, &mut c2, &mut d] {
            v.sort_by(f64::total_cmp);
        }
        println!("medians [us]: advance_to {:.2}, outputs {:.2}, fmi2DoStep {:.2}, fmi2GetReal {:.2}", a[1000] * 1e6, b[1000] * 1e6, c2[1000] * 1e6, d[1000] * 1e6);
    }
    gaps.sort_by(f64::total_cmp);
    sims.sort_by(f64::total_cmp);
    let (gap, step) = (gaps[gaps.len() / 2], sims[sims.len() / 2]);
    println!("lockstep, 3000 steps: median step {:.2} us, median FMU-layer overhead {:.2} us per fmi2DoStep + fmi2GetReal = {:.1} % of the step", step * 1e6, gap * 1e6, 100.0 * gap / step);
    // Lockstep check: the two sides are in the same state.
    assert!((fmu.t - sim.time()).abs() < 1e-6, "{} vs {}", fmu.t, sim.time());
    let o = sim.outputs();
    println!("lockstep check: payload x {} (simulator) vs {} (FMU), t {} vs {}", o.payload_m.x, fmu.values[0], sim.time(), fmu.t);
    // The same work on both sides, so the same state (a sliver step on one
    // side once put them 1e-8 m apart; the accumulated time leaves ~1e-15 m).
    assert!((o.payload_m.x - fmu.values[0]).abs() < 1e-9, "the two sides drifted apart: the gap is not the FMU layer alone");
    // On the same memory: the FMU instance's own simulator, stepped directly
    // or through the FMI calls, the side drawn at random for each step (the
    // gust renewals come every second or third step, with the pieces'
    // interval: turns would put them all on one side), the advance and the
    // read of every output timed apart.
    let mut t: [Vec<f64>; 4] = Default::default();
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    for _ in 0..6000 {
        seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        let side = (seed >> 63) as usize;
        let t0 = std::time::Instant::now();
        let t1 = if side == 0 { fmu.advance_direct() } else { fmu.advance() };
        if side == 0 { fmu.read_direct() } else { fmu.read() };
        let t2 = std::time::Instant::now();
        t[2 * side].push((t1 - t0).as_secs_f64());
        t[2 * side + 1].push((t2 - t1).as_secs_f64());
    }
    // Means of the fastest 90 % (the steps' times are two modes, with and
    // without a renewal, so a median jumps between them; the slowest tenth
    // holds the interrupts).
    let [advance, outputs, do_step, get_real] = t.map(|mut v| {
        v.sort_by(f64::total_cmp);
        let kept = &v[..v.len() * 9 / 10];
        kept.iter().sum::<f64>() / kept.len() as f64 * 1e6
    });
    println!(
        "same instance, 6000 steps, each side drawn at random, means of the fastest 90 % [us]: advance_to {advance:.2} / fmi2DoStep {do_step:.2}, outputs {outputs:.2} / fmi2GetReal {get_real:.2}: the FMU layer {:.2} us = {:.1} % of the step",
        do_step + get_real - advance - outputs,
        100.0 * (do_step + get_real - advance - outputs) / (advance + outputs)
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(50).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
