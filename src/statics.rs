//! Static equilibrium of the lumped-mass model in still air: the initial state.
//!
//! A single cable between two fixed ends is solved exactly, for the lumped
//! model, by shooting: guess the tension (H, V) of the bottom element, march
//! node by node up the cable (each internal node's balance gives the next
//! element's tension; each element's stretched length follows from its
//! tension), and correct (H, V) by Newton until the top node lands on the
//! target. The whole antenna is then solved for the tethers' unstretched
//! lengths that balance the payload at its desired position, with the leash
//! hanging vertically above it.

use crate::params::Params;
use crate::physics::cable::ElementProps;
use nalgebra::{DMatrix, DVector, Vector3};

/// The static shape of one cable between two fixed ends.
#[derive(Debug, Clone)]
pub struct HangingCable {
    /// Node positions from the bottom end to the top end [m].
    pub positions: Vec<Vector3<f64>>,
    /// Tension of each element, bottom first [N].
    pub tension_n: Vec<f64>,
    /// Force of the top element on the top node [N] (its weight share excluded).
    pub pull_on_top_n: Vector3<f64>,
    /// The bottom element's horizontal and vertical tension (H, V) [N]: the
    /// shooting's unknowns, a warm start for a nearby shape.
    pub bottom_hv_n: (f64, f64),
}

/// A failed static solve.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticsError(pub String);

impl std::fmt::Display for StaticsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "static equilibrium: {}", self.0)
    }
}

impl std::error::Error for StaticsError {}

/// Marches up the cable from tension (h, v) of the bottom element; returns the
/// top node's (horizontal, vertical) offset from the bottom and the top
/// element's vertical tension.
fn march(props: &[ElementProps], lengths: &[f64], g: f64, h: f64, v: f64, mut visit: impl FnMut(usize, f64, f64, f64)) -> (f64, f64, f64) {
    let (mut x, mut z, mut tz) = (0.0, 0.0, v);
    let n = props.len();
    for k in 0..n {
        let t = h.hypot(tz);
        let l = lengths[k] * (1.0 + t / props[k].ea_n);
        x += l * h / t;
        z += l * tz / t;
        visit(k, x, z, t);
        if k + 1 < n {
            tz += 0.5 * g * (props[k].mass_per_length_kg_m * lengths[k] + props[k + 1].mass_per_length_kg_m * lengths[k + 1]);
        }
    }
    (x, z, tz)
}

/// Solves the static shape of a cable of elements `props` with unstretched
/// lengths `lengths` [m], hanging in gravity `g` between `bottom` and `top`
/// (the top must not lie straight above the bottom).
pub fn hang(props: &[ElementProps], lengths: &[f64], bottom: Vector3<f64>, top: Vector3<f64>, g: f64) -> Result<HangingCable, StaticsError> {
    hang_from(props, lengths, bottom, top, g, None)
}

/// [`hang`] from the bottom tension (H, V) `guess` of a nearby shape (a warm
/// start), or from the straight chord or parabola when `None`.
pub fn hang_from(props: &[ElementProps], lengths: &[f64], bottom: Vector3<f64>, top: Vector3<f64>, g: f64, guess: Option<(f64, f64)>) -> Result<HangingCable, StaticsError> {
    let n = props.len();
    assert_eq!(n, lengths.len());
    let d = top - bottom;
    let span = d.x.hypot(d.y);
    if span < 1e-9 {
        return Err(StaticsError("a tether end lies straight above the other".into()));
    }
    let e_h = Vector3::new(d.x / span, d.y / span, 0.0);
    let rise = d.z;
    let chord = span.hypot(rise);
    let s: f64 = lengths.iter().sum();
    let weight: f64 = props.iter().zip(lengths).map(|(p, l)| p.mass_per_length_kg_m * l * g).sum();
    let ea = props[0].ea_n;
    // Initial guess: a straight stretched chord, or a parabola for a slack one.
    let (mut h, mut v) = if s < chord {
        let t = ea * (chord / s - 1.0);
        (t * span / chord, t * rise / chord - 0.5 * weight)
    } else {
        let sag = (3.0 * chord * (s - chord) / 8.0).sqrt().max(1e-3 * chord);
        let h = (weight / s) * span * span / (8.0 * sag);
        (h, h * rise / span - 0.5 * weight)
    };
    if let Some((gh, gv)) = guess.filter(|(gh, gv)| gh.is_finite() && *gh > 0.0 && gv.is_finite()) {
        (h, v) = (gh, gv);
    }
    let resid = |h: f64, v: f64| {
        let (x, z, _) = march(props, lengths, g, h, v, |_, _, _, _| {});
        (x - span, z - rise)
    };
    let tol = 1e-10 * chord.max(1.0);
    let mut r = resid(h, v);
    // From a guess, one Newton step at least: a guess inside the tolerance
    // would otherwise end at a miss of up to `tol`, noise the outer solve's
    // finite differences see (quadratic convergence then lands far under it).
    let warm = guess.is_some();
    'shoot: for iteration in 0..200 {
        let norm = r.0.hypot(r.1);
        if norm < tol && !(warm && iteration == 0) {
            break;
        }
        let scale = h.abs().max(v.abs()).max(1.0);
        let eps = 1e-7 * scale;
        let rh = resid(h + eps, v);
        let rv = resid(h, v + eps);
        let (j11, j21) = ((rh.0 - r.0) / eps, (rh.1 - r.1) / eps);
        let (j12, j22) = ((rv.0 - r.0) / eps, (rv.1 - r.1) / eps);
        let det = j11 * j22 - j12 * j21;
        if !det.is_finite() || det == 0.0 {
            return Err(StaticsError("singular Jacobian in the cable shooting".into()));
        }
        let dh = -(j22 * r.0 - j12 * r.1) / det;
        let dv = -(-j21 * r.0 + j11 * r.1) / det;
        let mut step = 1.0;
        loop {
            let (hn, vn) = (h + step * dh, v + step * dv);
            if hn > 0.0 {
                let rn = resid(hn, vn);
                if rn.0.hypot(rn.1) < norm || step < 1e-6 {
                    h = hn;
                    v = vn;
                    r = rn;
                    break;
                }
                if norm < tol {
                    break 'shoot; // the warm guess was at the noise floor already
                }
            }
            step *= 0.5;
            if step < 1e-12 {
                return Err(StaticsError("cable shooting line search failed".into()));
            }
        }
    }
    if r.0.hypot(r.1) > 1e3 * tol {
        return Err(StaticsError(format!("cable shooting did not converge (miss {:.3e} m)", r.0.hypot(r.1))));
    }
    let mut positions = vec![bottom; n + 1];
    let mut tension_n = vec![0.0; n];
    let (_, _, v_top) = march(props, lengths, g, h, v, |k, x, z, t| {
        positions[k + 1] = bottom + e_h * x + Vector3::z() * z;
        tension_n[k] = t;
    });
    positions[n] = top; // land exactly on the target (the miss is below `tol`)
    let pull_on_top_n = -(e_h * h + Vector3::z() * v_top);
    Ok(HangingCable { positions, tension_n, pull_on_top_n, bottom_hv_n: (h, v) })
}

/// The antenna at rest: tether lengths and every node's position.
#[derive(Debug, Clone)]
pub struct Equilibrium {
    /// Payload position (= the desired one) [m].
    pub payload: Vector3<f64>,
    /// Unstretched length of each tether [m].
    pub tether_length_m: Vec<f64>,
    /// Static shape of each tether, winch first.
    pub tethers: Vec<HangingCable>,
    /// Leash node positions, payload first, aerostat last [m].
    pub leash_positions: Vec<Vector3<f64>>,
    /// Leash element tensions, bottom first [N].
    pub leash_tension_n: Vec<f64>,
}

/// Finds the unstretched lengths of tethers from `winches` to `payload` whose
/// pulls balance `up_force_n` (every other force on the payload node, the
/// tethers' own half-element weights excluded). Three tethers fix them. With
/// more, the balance leaves N − 3 of them free, and the criterion is the
/// least tension: the tensions at the payload are the set of least Σ T² that
/// balances it (T = Aᵀλ for the pulls' directions A), so equal when the
/// winches stand symmetrically about the payload (zenith 0).
pub fn balance_tethers(
    winches: &[Vector3<f64>],
    payload: Vector3<f64>,
    up_force_n: Vector3<f64>,
    props: &[ElementProps],
    g: f64,
) -> Result<(Vec<f64>, Vec<HangingCable>), StaticsError> {
    balance_tethers_from(winches, payload, up_force_n, props, g, None)
}

/// [`balance_tethers`] from the unstretched lengths `warm` of a nearby
/// balance (a warm start: a few Newton steps instead of the march from the
/// straight chords), or from the chords when `None`.
pub fn balance_tethers_from(
    winches: &[Vector3<f64>],
    payload: Vector3<f64>,
    up_force_n: Vector3<f64>,
    props: &[ElementProps],
    g: f64,
    warm: Option<&[f64]>,
) -> Result<(Vec<f64>, Vec<HangingCable>), StaticsError> {
    let n = props.len();
    let nt = winches.len();
    let mu_top = props[n - 1].mass_per_length_kg_m;
    let ea = props[0].ea_n;
    let share = 1.0 / n as f64;
    // Straight-chord guess: tensions along the chords balancing the up force.
    let dirs: Vec<Vector3<f64>> = winches.iter().map(|w| (w - payload).normalize()).collect();
    let a = DMatrix::from_fn(3, nt, |r, c| dirs[c][r]);
    let rhs = DVector::from_column_slice((-up_force_n).as_slice());
    let aat = &a * a.transpose();
    let t0 = a.transpose() * aat.lu().solve(&rhs).ok_or_else(|| StaticsError("winches are collinear with the payload".into()))?;
    if t0.iter().any(|&t| t <= 0.0) {
        return Err(StaticsError("this payload position cannot be held with every tether taut".into()));
    }
    let mut s: Vec<f64> = match warm {
        Some(w) if w.len() == nt && w.iter().all(|l| l.is_finite() && *l > 0.0) => w.to_vec(),
        _ => (0..nt).map(|j| (winches[j] - payload).norm() / (1.0 + t0[j] / ea)).collect(),
    };
    // Warm: each tether's shooting starts from its last (H, V) (a cold solve
    // keeps the chord guesses, so the initial equilibrium is what it was).
    let guesses = std::cell::RefCell::new(vec![None; nt]);
    let residual = |s: &[f64]| -> Result<(Vector3<f64>, Vec<HangingCable>), StaticsError> {
        let mut f = up_force_n;
        let mut shapes = Vec::with_capacity(nt);
        for j in 0..nt {
            let lengths = vec![s[j] * share; n];
            let c = hang_from(props, &lengths, winches[j], payload, g, guesses.borrow()[j])?;
            if warm.is_some() {
                guesses.borrow_mut()[j] = Some(c.bottom_hv_n);
            }
            f += c.pull_on_top_n - Vector3::z() * (0.5 * g * mu_top * s[j] * share);
            shapes.push(c);
        }
        Ok((f, shapes))
    };
    let scale = up_force_n.norm().max(1.0);
    if nt > 3 {
        return least_tension(&mut s, &residual, scale);
    }
    for _ in 0..100 {
        let (r, shapes) = residual(&s)?;
        if r.norm() < 1e-9 * scale {
            return Ok((s, shapes));
        }
        let mut jac = DMatrix::zeros(3, nt);
        for j in 0..nt {
            let eps = 1e-7 * s[j];
            let mut sp = s.clone();
            sp[j] += eps;
            let (rp, _) = residual(&sp)?;
            for k in 0..3 {
                jac[(k, j)] = (rp[k] - r[k]) / eps;
            }
        }
        let jjt = &jac * jac.transpose();
        let y = jjt.lu().solve(&DVector::from_column_slice(r.as_slice())).ok_or_else(|| StaticsError("singular tether Jacobian".into()))?;
        let ds = -(jac.transpose() * y);
        // Damp steps that would change a length by more than 1 %.
        let worst = (0..nt).map(|j| ds[j].abs() / s[j]).fold(0.0, f64::max);
        let damp = if worst > 0.01 { 0.01 / worst } else { 1.0 };
        for j in 0..nt {
            s[j] += damp * ds[j];
        }
    }
    Err(StaticsError("tether lengths did not converge".into()))
}

/// The residual of more than three tethers of lengths `s`: the force balance
/// (3 rows) and the part of the tensions at the payload outside the range of
/// Aᵀ (N rows), the pulls' unit directions A, which is zero at the
/// least-Σ T² balance; both in newtons.
fn least_tension_residual(f: Vector3<f64>, shapes: &[HangingCable]) -> DVector<f64> {
    let nt = shapes.len();
    let t = DVector::from_iterator(nt, shapes.iter().map(|c| c.pull_on_top_n.norm()));
    let a = DMatrix::from_fn(3, nt, |r, c| shapes[c].pull_on_top_n[r] / t[c]);
    let aat = &a * a.transpose();
    let lambda = aat.lu().solve(&(&a * &t)).unwrap_or_else(|| DVector::zeros(3));
    let off = &t - a.transpose() * lambda;
    DVector::from_iterator(3 + nt, f.iter().copied().chain(off.iter().copied()))
}

/// Gauss–Newton on [`least_tension_residual`] from lengths `s`.
fn least_tension(
    s: &mut [f64],
    residual: &impl Fn(&[f64]) -> Result<(Vector3<f64>, Vec<HangingCable>), StaticsError>,
    scale: f64,
) -> Result<(Vec<f64>, Vec<HangingCable>), StaticsError> {
    let nt = s.len();
    for _ in 0..200 {
        let (f, shapes) = residual(s)?;
        let r = least_tension_residual(f, &shapes);
        if r.norm() < 1e-9 * scale {
            return Ok((s.to_vec(), shapes));
        }
        let mut jac = DMatrix::zeros(3 + nt, nt);
        for j in 0..nt {
            let eps = 1e-7 * s[j];
            let mut sp = s.to_vec();
            sp[j] += eps;
            let (fp, shapes_p) = residual(&sp)?;
            jac.set_column(j, &((least_tension_residual(fp, &shapes_p) - &r) / eps));
        }
        let ds = (jac.transpose() * &jac).lu().solve(&(-(jac.transpose() * &r))).ok_or_else(|| StaticsError("singular tether Jacobian".into()))?;
        let worst = (0..nt).map(|j| ds[j].abs() / s[j]).fold(0.0, f64::max);
        let damp = if worst > 0.01 { 0.01 / worst } else { 1.0 };
        for j in 0..nt {
            s[j] += damp * ds[j];
        }
    }
    Err(StaticsError("tether lengths did not converge to the least-tension balance".into()))
}

/// The equilibrium of the whole antenna of `params` in still air, with the
/// payload at its desired position and the leash straight above it.
pub fn equilibrium(params: &Params) -> Result<Equilibrium, StaticsError> {
    equilibrium_at(params, Vector3::from(params.geometry.desired_payload_position()), None)
}

/// The inverse statics: the still-air equilibrium of the antenna of `params`
/// with the payload at `p` (the leash straight above it), from the tether
/// lengths `warm` of a nearby one if given.
pub fn equilibrium_at(params: &Params, p: Vector3<f64>, warm: Option<&[f64]>) -> Result<Equilibrium, StaticsError> {
    let geo = &params.geometry;
    let g = params.environment.gravity_m_s2;
    let rho = params.environment.air_density_kg_m3;
    // Leash, from the aerostat down: node balances give each element's tension.
    let nl = geo.leash_elements;
    let lp = ElementProps::from_rope(&params.leash, rho);
    let ll = geo.leash_length_m / nl as f64;
    let w_el = lp.mass_per_length_kg_m * ll * g;
    let mut leash_tension_n = vec![0.0; nl];
    leash_tension_n[nl - 1] = params.aerostat.buoyancy_n - g * params.aerostat.mass_kg - 0.5 * w_el;
    for k in (0..nl - 1).rev() {
        leash_tension_n[k] = leash_tension_n[k + 1] - w_el;
    }
    if leash_tension_n[0] <= 0.0 {
        return Err(StaticsError("the aerostat cannot lift its leash".into()));
    }
    let mut leash_positions = vec![p; nl + 1];
    for k in 0..nl {
        leash_positions[k + 1] = leash_positions[k] + Vector3::z() * ll * (1.0 + leash_tension_n[k] / lp.ea_n);
    }
    let up = Vector3::z() * (leash_tension_n[0] + params.payload.buoyancy_n - g * (params.payload.mass_kg + 0.5 * lp.mass_per_length_kg_m * ll));
    let tp = ElementProps::from_rope(&params.tether, rho);
    let props = vec![tp; geo.tether_elements];
    let winches: Vec<Vector3<f64>> = (0..geo.tethers).map(|j| Vector3::from(geo.winch_position(j))).collect();
    let (tether_length_m, tethers) = balance_tethers_from(&winches, p, up, &props, g, warm)?;
    Ok(Equilibrium { payload: p, tether_length_m, tethers, leash_positions, leash_tension_n })
}
