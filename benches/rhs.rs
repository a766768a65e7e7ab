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
use tethered_aerostat::integrate::{Integrator, OdeSystem, Rk4};
use tethered_aerostat::lar;
use tethered_aerostat::{Params, Simulator};

const T: f64 = 10.0;

fn params(elements: usize) -> Params {
    let mut p = Params::scenario_a();
    p.geometry.tether_elements = elements;
    p
}

/// The antenna with the wind on and gust pieces started at its equilibrium.
fn windy(elements: usize) -> lar::Antenna {
    let mut a = lar::build(&params(elements)).expect("builds");
    a.system.wind_active = true;
    let y = a.y0.clone();
    (a.system.wind_run_m, a.system.wind_run_t_s) = (10.0 * (T - 5.0), T);
    a.system.renew_gusts(T, &y, 0.0, 1e-12);
    a
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("rhs");
    for n in [10usize, 20, 40, 80, 160] {
        let mut a = windy(n);
        let y = a.y0.clone();
        let mut dy = vec![0.0; a.system.dim()];
        g.throughput(Throughput::Elements((3 * n + 2) as u64));
        g.bench_with_input(BenchmarkId::new("eval", n), &n, |b, _| b.iter(|| a.system.rhs(black_box(T), black_box(&y), &mut dy)));
    }
    g.finish();

    let mut g = c.benchmark_group("rk4_step_1ms");
    for n in [10usize, 20, 40, 80, 160] {
        let mut a = windy(n);
        let y0 = a.y0.clone();
        let mut rk = Rk4::new(a.system.dim());
        let mut y = y0.clone();
        g.throughput(Throughput::Elements((3 * n + 2) as u64));
        g.bench_with_input(BenchmarkId::new("step", n), &n, |b, _| {
            b.iter(|| {
                y.copy_from_slice(&y0);
                rk.step(&mut a.system, black_box(T), 1e-3, &mut y)
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("gusts");
    for n in [10usize, 40, 160] {
        let mut a = windy(n);
        let y = a.y0.clone();
        // The renewal at the end of the finest piece (the coarser ones end
        // later): only that piece changes, and only it is put back each time.
        let finest = a.system.gust_pieces.groups.last().expect("pieces").clone();
        let end = finest.end_s;
        g.bench_with_input(BenchmarkId::new("renew_finest", n), &n, |b, _| {
            b.iter(|| {
                a.system.gust_pieces.groups.last_mut().expect("pieces").clone_from(&finest);
                a.system.renew_gusts(black_box(end), black_box(&y), 0.0, 1e-12)
            })
        });
        g.bench_with_input(BenchmarkId::new("start_all", n), &n, |b, _| {
            b.iter(|| {
                a.system.gust_pieces.clear();
                a.system.renew_gusts(black_box(T), black_box(&y), 0.0, 1e-12)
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
