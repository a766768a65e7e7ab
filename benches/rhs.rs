//! Cost of one right-hand-side evaluation, of one RK4 step, and of one 10 ms
//! communication interval (`Simulator::advance_to`) for the default system
//! (3 × 10 tether elements, 2 leash elements, turbulence and control on) and
//! for 20, 40, 80, 160 elements per tether; plus the cost of renewing the
//! finest gust pieces, and of starting all of them. The wind is on (t = 10 s, after the 5 s onset) so every drag term
//! is live.
//!
//!   cargo bench --bench rhs

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use tethered_aerostat::forcing::WindClock;
use tethered_aerostat::integrate::{Integrator, OdeSystem, Rk4};
use tethered_aerostat::lar;
use tethered_aerostat::plant::Plant;
use tethered_aerostat::{Params, Simulator};

const T: f64 = 10.0;

fn params(elements: usize) -> Params {
    let mut p = Params::scenario_a();
    p.geometry.tether_elements = elements;
    p
}

/// The antenna with the wind on and gust pieces started at its
/// equilibrium, and that state.
fn windy(elements: usize) -> (Plant, Vec<f64>) {
    let a = lar::build(&params(elements)).expect("builds");
    let mut p = a.plant;
    p.clock = WindClock { active: true, run_m: 10.0 * (T - 5.0), run_t_s: T };
    p.prepare_step(T, T, &a.y0);
    (p, a.y0)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("rhs");
    for n in [10usize, 20, 40, 80, 160] {
        let (mut a, y) = windy(n);
        let mut dy = vec![0.0; a.dim()];
        g.throughput(Throughput::Elements((3 * n + 2) as u64));
        g.bench_with_input(BenchmarkId::new("eval", n), &n, |b, _| b.iter(|| a.rhs().evaluate(black_box(T), black_box(&y), &mut dy)));
    }
    g.finish();

    let mut g = c.benchmark_group("rk4_step_1ms");
    for n in [10usize, 20, 40, 80, 160] {
        let (mut a, y0) = windy(n);
        let mut rk = Rk4::new(a.dim());
        let mut y = y0.clone();
        g.throughput(Throughput::Elements((3 * n + 2) as u64));
        g.bench_with_input(BenchmarkId::new("step", n), &n, |b, _| {
            b.iter(|| {
                y.copy_from_slice(&y0);
                rk.step(&mut a, black_box(T), 1e-3, &mut y)
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("gusts");
    for n in [10usize, 40, 160] {
        let (mut a, y) = windy(n);
        // The renewal at the end of the finest piece (the coarser ones end
        // later), through the same step preparation a run makes: only that
        // piece changes, and only it is put back each time.
        let finest = a.pieces.groups.last().expect("pieces").clone();
        let end = finest.end_s;
        g.bench_with_input(BenchmarkId::new("renew_finest", n), &n, |b, _| {
            b.iter(|| {
                a.pieces.groups.last_mut().expect("pieces").clone_from(&finest);
                a.prepare_step(black_box(end), end + 1e-3, black_box(&y))
            })
        });
        g.bench_with_input(BenchmarkId::new("start_all", n), &n, |b, _| {
            b.iter(|| {
                a.pieces.clear();
                a.prepare_step(black_box(T), T, black_box(&y))
            })
        });
    }
    g.finish();

    // One FMI communication interval of the default system, through the simulator.
    let mut g = c.benchmark_group("advance_10ms");
    let mut sim = Simulator::new(Params::scenario_a()).expect("builds");
    sim.advance_to(T).expect("runs");
    let start = sim.state().clone();
    g.bench_function("default", |b| {
        b.iter(|| {
            sim.restore(&start).expect("restores");
            sim.advance_to(black_box(T + 0.01)).expect("runs")
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
