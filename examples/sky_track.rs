//! The receiver along a sky track: an hour on a source, or a slew.
//!
//! ```text
//! cargo run --release --example sky_track -- track [--dec 30] [--latitude 49.32] [--bearing 0] [--hours 1] [--lead-in 0]
//! cargo run --release --example sky_track -- slew [--to 60] [--minutes 10] [--azimuth 0]
//! cargo run --release --example sky_track -- ff-cost     (the inverse statics' cost, warm and cold)
//! cargo run --release --example sky_track -- mesh        (the fixed-proportion mesh at zenith 0 and 60: element lengths, convergence)
//!   common: [--wind 10] [--no-turbulence] [--seed N] [--no-pid] [--no-ff] [--gains a|b] [--type 0|1|2] [--method 0|1|2|3] [--comm 0.1] [--remesh] [--elements 10] [--out out/sky]
//!   (gains: the paper's scenario A or B; default A for a track, B for a slew; --type: controller.type,
//!   1 the zenith-scheduled PID, 2 the gain-scheduled LQR, which follow the moving zenith)
//! ```
//!
//! The track is centred on the source's transit and clipped to zenith ≤ 60°
//! (shorter if the source spends less than the asked time there). Both run
//! with the mean wind (default 10 m/s toward azimuth 0 from t = 5 s) and
//! gusts. Writes `<out>/<name>.csv` (t, pointing, errors, tensions,
//! lengths, feed-forward lengths, winch speeds and powers, element counts)
//! and prints the summary (with the element counts and the mesh changes); `benches/plot_sky_track.py` draws the PNGs.

use std::io::Write as _;
use std::time::Instant;
use tethered_aerostat::fmu::variables::method_from_code;
use tethered_aerostat::sky::{self, Site, Track};
use tethered_aerostat::{Params, Simulator};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).map(|s| s.parse::<f64>().unwrap_or_else(|_| panic!("{name} takes a number")));
    let flag = |name: &str| args.iter().any(|a| a == name);
    let mode = args.first().map(String::as_str).unwrap_or("track");
    let (track, t_end, name) = match mode {
        "track" => {
            let site = Site { latitude_deg: arg("--latitude").unwrap_or(sky::DRAO_LATITUDE_DEG), winch1_bearing_deg: arg("--bearing").unwrap_or(0.0) };
            let dec = arg("--dec").unwrap_or(30.0);
            let hours = arg("--hours").unwrap_or(1.0);
            let Some(h60) = site.hour_angle_at_zenith(dec, 60.0) else {
                eprintln!("a source at declination {dec} never rises above zenith 60 at latitude {}", site.latitude_deg);
                std::process::exit(2);
            };
            // Centred on transit, within zenith 60 (a margin of 1e-6 deg).
            let half = (hours * 3600.0 * sky::SIDEREAL_RATE_DEG_S / 2.0).min(h60 - 1e-6);
            let t_end = 2.0 * half / sky::SIDEREAL_RATE_DEG_S;
            let lead_in_s = arg("--lead-in").unwrap_or(0.0);
            (Track::Source { site, dec_deg: dec, start_hour_angle_deg: -half, lead_in_s }, t_end + 0.5 * lead_in_s, format!("track_dec{dec}"))
        }
        "slew" => {
            let minutes = arg("--minutes").unwrap_or(10.0);
            let track = Track::Slew { azimuth_deg: arg("--azimuth").unwrap_or(0.0), from_zenith_deg: 0.0, to_zenith_deg: arg("--to").unwrap_or(60.0), duration_s: minutes * 60.0 };
            // A minute past the slew's end to settle.
            (track, minutes * 60.0 + 60.0, "slew".to_string())
        }
        "ff-cost" => {
            ff_cost();
            return;
        }
        "mesh" => {
            mesh();
            return;
        }
        m => {
            eprintln!("mode must be track, slew or ff-cost, not {m}");
            std::process::exit(2);
        }
    };
    let mut p = track.initial_params(Params::scenario_a());
    p.wind.speed_m_s = arg("--wind").unwrap_or(10.0);
    p.turbulence.enabled = !flag("--no-turbulence");
    if let Some(seed) = arg("--seed") {
        p.turbulence.seed = seed as u64;
    }
    // The scenario-A gains go unstable near zenith 60 (the winches then
    // oscillate in still air): the slew takes the paper's scenario-B gains.
    let gains_b = match args.iter().position(|a| a == "--gains").and_then(|i| args.get(i + 1)).map(String::as_str) {
        Some("a") => false,
        Some("b") => true,
        Some(g) => panic!("--gains a or b, not {g}"),
        None => mode == "slew",
    };
    if gains_b {
        p.controller = tethered_aerostat::params::Controller::scenario_b();
    }
    if let Some(code) = arg("--type") {
        p.control.kind = tethered_aerostat::fmu::variables::controller_type_from_code(code as i32).expect("--type 0, 1 or 2");
    }
    p.controller.enabled = !flag("--no-pid");
    p.controller.feed_forward = !flag("--no-ff");
    p.geometry.tether_remesh = flag("--remesh");
    if let Some(e) = arg("--elements") {
        p.geometry.tether_elements = e as usize;
    }
    let name = if p.geometry.tether_remesh { format!("{name}_remesh") } else { name };
    if let Some(m) = arg("--method") {
        p.solver.method = method_from_code(m as i32).expect("--method 0, 1, 2 or 3");
    }
    let comm = arg("--comm").unwrap_or(0.1);
    let out_dir = args.iter().position(|a| a == "--out").and_then(|i| args.get(i + 1)).cloned().unwrap_or_else(|| "out/sky".into());
    std::fs::create_dir_all(&out_dir).expect("create the output directory");
    let path = format!("{out_dir}/{name}.csv");
    let mut csv = std::io::BufWriter::new(std::fs::File::create(&path).expect("create the CSV"));
    writeln!(csv, "t,zenith,azimuth,focal_plane,out_of_plane,T1,T2,T3,l1,l2,l3,ff1,ff2,ff3,v1,v2,v3,P1,P2,P3,n1,n2,n3").unwrap();

    let mut sim = Simulator::new(p).unwrap_or_else(|e| panic!("{e}"));
    let n = sim.tethers();
    let mut last: Option<(f64, Vec<f64>)> = None;
    let (mut peak_fp, mut peak_oop, mut peak_power, mut peak_speed, mut peak_tension) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut fp_after_onset = Vec::new();
    let (mut min_len, mut max_len) = (vec![f64::INFINITY; n], vec![0.0f64; n]);
    // Element counts: at the start, their range, and the changes (elements
    // added or removed, counted between communication points).
    let start_elements = sim.tether_elements();
    let (mut last_elements, mut min_el, mut max_el) = (start_elements.clone(), start_elements.clone(), start_elements.clone());
    let mut mesh_changes = vec![0usize; n];
    // The adaptive schemes' work: a mesh change starts a fresh stepper (its
    // counters from zero), so the finished steppers' counts are summed.
    let (mut work_done, mut work_last) = (tethered_aerostat::integrate::StepStats::default(), sim.solver_stats());
    let wall = Instant::now();
    let result = sky::follow(&mut sim, &track, comm, t_end, |sim| {
        let t = sim.time();
        let o = sim.outputs();
        let [za, az] = sim.pointing_now_deg();
        // Winch speed: reel-in positive, the lengths' backward difference;
        // power T · speed (positive: the winch works against the tension).
        let speed: Vec<f64> = match &last {
            Some((t0, l0)) if t > *t0 => (0..n).map(|j| -(o.tether_length_m[j] - l0[j]) / (t - t0)).collect(),
            _ => vec![0.0; n],
        };
        let power: Vec<f64> = (0..n).map(|j| o.winch_tension_n[j] * speed[j]).collect();
        last = Some((t, o.tether_length_m.clone()));
        if t >= sim.params().wind.onset_s {
            fp_after_onset.push(o.focal_plane_error_m);
        }
        peak_fp = peak_fp.max(o.focal_plane_error_m);
        peak_oop = peak_oop.max(o.out_of_plane_error_m.abs());
        for j in 0..n {
            peak_power = peak_power.max(power[j].abs());
            peak_speed = peak_speed.max(speed[j].abs());
            peak_tension = peak_tension.max(o.winch_tension_n[j]);
            min_len[j] = min_len[j].min(o.tether_length_m[j]);
            max_len[j] = max_len[j].max(o.tether_length_m[j]);
        }
        let work = sim.solver_stats();
        if work.steps < work_last.steps {
            work_done = work_done + work_last;
        }
        work_last = work;
        let elements = sim.tether_elements();
        for j in 0..n {
            mesh_changes[j] += elements[j].abs_diff(last_elements[j]);
            min_el[j] = min_el[j].min(elements[j]);
            max_el[j] = max_el[j].max(elements[j]);
        }
        let mut row: Vec<String> = [t, za, az, o.focal_plane_error_m, o.out_of_plane_error_m]
            .into_iter()
            .chain(o.winch_tension_n.iter().copied())
            .chain(o.tether_length_m.iter().copied())
            .chain(o.feed_forward_length_m.iter().copied())
            .chain(speed.iter().copied())
            .chain(power.iter().copied())
            .map(|v| format!("{v:.6e}"))
            .collect();
        row.extend(elements.iter().map(|e| e.to_string()));
        last_elements = elements;
        writeln!(csv, "{}", row.join(",")).unwrap();
    });
    let secs = wall.elapsed().as_secs_f64();
    csv.flush().unwrap();
    fp_after_onset.sort_by(f64::total_cmp);
    let median = fp_after_onset.get(fp_after_onset.len() / 2).copied().unwrap_or(f64::NAN);
    println!("{name}: {:.0} s simulated ({:?}), {secs:.1} s wall, real-time factor {:.0}", sim.time(), sim.params().solver.method, sim.time() / secs);
    if let Err(e) = result {
        println!("  stopped early: {e}");
    }
    println!("  focal-plane error: peak {:.4} m, median {:.4} m; out-of-plane peak {:.4} m", peak_fp, median, peak_oop);
    println!("  winch speed peak {:.3} m/s, power peak {:.1} kW, tension peak {:.1} kN", peak_speed, peak_power / 1e3, peak_tension / 1e3);
    for j in 0..n {
        println!("  tether {}: length {:.1} .. {:.1} m", j + 1, min_len[j], max_len[j]);
    }
    let list = |v: &[usize]| v.iter().map(usize::to_string).collect::<Vec<_>>().join("/");
    println!(
        "  elements: {} at the start, {} at the end ({} .. {}), {} mesh changes ({})",
        list(&start_elements),
        list(&last_elements),
        list(&min_el),
        list(&max_el),
        mesh_changes.iter().sum::<usize>(),
        list(&mesh_changes)
    );
    let work = work_done + work_last;
    if work.steps > 0 {
        println!("  solver: {} steps ({} rejected), {} evaluations, {} factorisations", work.steps, work.rejected, work.evaluations, work.factorizations);
    }
    println!("  wrote {path}");
}

/// Times the inverse statics along the default track: warm-started from the
/// last solution 0.1 s (and 1 s) of sidereal motion apart, and from the straight chords.
fn ff_cost() {
    use tethered_aerostat::forcing::pointing::desired_point;
    use tethered_aerostat::statics::equilibrium_at;
    let site = Site::default();
    let p = Params::default();
    let point = |h: f64| {
        let [za, az] = site.pointing(30.0, h);
        desired_point(p.geometry.hemisphere_radius_m, za, az)
    };
    for dt in [0.1, 1.0, 10.0] {
        let n = 2000;
        let mut warm = equilibrium_at(&p, point(-7.5), None).unwrap().tether_length_m;
        let start = Instant::now();
        for k in 1..=n {
            warm = equilibrium_at(&p, point(-7.5 + k as f64 * dt * sky::SIDEREAL_RATE_DEG_S), Some(&warm)).unwrap().tether_length_m;
        }
        println!("warm start {dt} s apart: {:.1} us per solve", start.elapsed().as_secs_f64() / n as f64 * 1e6);
    }
    let n = 200;
    let start = Instant::now();
    for k in 0..n {
        std::hint::black_box(equilibrium_at(&p, point(-7.5 + k as f64 * 0.075), None).unwrap());
    }
    println!("cold (straight chords): {:.1} us per solve", start.elapsed().as_secs_f64() / n as f64 * 1e6);
}

/// The price of the fixed-proportion mesh (every tether keeps its element
/// count whatever its length): at zenith 0 and at 60° toward winch 1, each
/// tether's element length and its winch-end tension and payload-end pull
/// against finer meshes of the same tether.
fn mesh() {
    use tethered_aerostat::statics::equilibrium_at;
    use tethered_aerostat::forcing::pointing::desired_point;
    for za in [0.0, 60.0] {
        let mut rows = Vec::new();
        for n in [10usize, 20, 40, 80, 160] {
            let mut p = Params::default();
            p.geometry.tether_elements = n;
            let eq = equilibrium_at(&p, desired_point(500.0, za, 0.0), None).unwrap();
            rows.push((n, eq.tether_length_m.clone(), eq.tethers.iter().map(|c| c.tension_n[0]).collect::<Vec<f64>>()));
        }
        let (_, l_fine, t_fine) = rows.last().cloned().unwrap();
        for (n, l, t) in &rows {
            let el: Vec<String> = l.iter().map(|l| format!("{:.1}", l / *n as f64)).collect();
            let dl: Vec<String> = l.iter().zip(&l_fine).map(|(a, b)| format!("{:+.3}", a - b)).collect();
            let dt: Vec<String> = t.iter().zip(&t_fine).map(|(a, b)| format!("{:+.1}", a - b)).collect();
            println!("zenith {za:>4}: n = {n:>3}: element {} m; length - n160 {} m; winch tension - n160 {} N", el.join("/"), dl.join("/"), dt.join("/"));
        }
    }
}
