//! Modes of a linear model: eigenvalues of A (balancing, Hessenberg form
//! and the double-shift QR iteration, written here), eigenvectors by inverse
//! iteration on A − λI in complex arithmetic (nalgebra 0.33 has no general
//! eigenvector routine for nonsymmetric matrices), and what moves in each:
//! the share of each group of nodes in the mode's kinetic energy and its
//! direction.

// The QR iteration and balancing are index arithmetic over rows and columns
// (the textbook form, checked against it): iterators would hide it.
#![allow(clippy::needless_range_loop)]

use super::{LinearError, StateSpace};
use crate::model::Model;
use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

/// One mode: an eigenvalue λ = −ζω_n ± iω_d of A (one of each complex pair,
/// the one with ω_d > 0) and its shape.
#[derive(Debug, Clone, Serialize)]
pub struct Mode {
    /// Real part of λ [1/s] (negative: decays).
    pub re: f64,
    /// Imaginary part of λ [rad/s] (≥ 0).
    pub im: f64,
    /// Undamped natural frequency ω_n = |λ| [rad/s].
    pub omega_n_rad_s: f64,
    /// Damped frequency ω_d / 2π [Hz] (0 for a real mode).
    pub frequency_hz: f64,
    /// Damping ratio ζ = −Re λ / |λ| (negative: unstable).
    pub damping_ratio: f64,
    /// Share of each node group (in `groups` order) in the kinetic energy.
    pub energy_share: Vec<f64>,
    /// Per group: the share of its kinetic energy along x, y and z.
    pub direction: Vec<[f64; 3]>,
    /// Amplitude of every free node's displacement, largest 1, x, y, z [-].
    pub node_amplitude: Vec<[f64; 3]>,
    /// Amplitude of the measured node (the payload) along its group's three
    /// axes, relative to the largest node displacement in the mode [-].
    pub measured_amplitude: [f64; 3],
    /// Short description: the leading group(s) and direction.
    pub description: String,
}

/// The modes of a state-space model, slowest first.
#[derive(Debug, Clone, Serialize)]
pub struct Modes {
    /// The group names, in the order of [`Mode::energy_share`].
    pub groups: Vec<String>,
    /// The modes, by increasing ω_n.
    pub modes: Vec<Mode>,
    /// Every eigenvalue (re, im), both of each pair, by increasing |λ|.
    pub eigenvalues: Vec<[f64; 2]>,
}

/// Balances `a` by powers of two (Parlett–Reinsch): returns the scaled
/// matrix D⁻¹ A D and D. It leaves the eigenvalues unchanged and evens the
/// rows and columns, which the axial stiffness (ω² ~ 1e6 s⁻²) next to the
/// identity blocks makes very uneven.
pub fn balance(mut a: DMatrix<f64>) -> (DMatrix<f64>, Vec<f64>) {
    let n = a.nrows();
    let mut d = vec![1.0; n];
    let mut done = false;
    while !done {
        done = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += a[(j, i)].abs();
                    r += a[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let (mut cc, mut rr) = (c, r);
            while cc < rr / 2.0 {
                cc *= 2.0;
                rr /= 2.0;
                f *= 2.0;
            }
            while cc > rr * 2.0 {
                cc /= 2.0;
                rr *= 2.0;
                f /= 2.0;
            }
            if (cc + rr) < 0.95 * s {
                done = false;
                d[i] *= f;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
            }
        }
    }
    (a, d)
}

/// Every eigenvalue of `a`, by increasing modulus: balancing, reduction
/// to Hessenberg form by stabilised elementary similarity transforms, then
/// the shifted double-step Francis QR iteration with exceptional shifts
/// (the classical EISPACK `hqr` scheme, written here: nalgebra 0.33's
/// `Schur` stalls on matrices as plain as two uncoupled oscillators of equal
/// frequency).
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, LinearError> {
    if a.iter().any(|v| !v.is_finite()) {
        return Err(LinearError("A holds non-finite entries".into()));
    }
    if a.nrows() != a.ncols() {
        return Err(LinearError("A is not square".into()));
    }
    let (ab, _) = balance(a.clone());
    let n = ab.nrows();
    let mut h: Vec<Vec<f64>> = (0..n).map(|i| ab.row(i).iter().copied().collect()).collect();
    hessenberg(&mut h);
    let mut ev = hqr(&mut h).ok_or_else(|| LinearError("the QR iteration did not converge".into()))?;
    ev.sort_by(|x, y| x.norm().total_cmp(&y.norm()).then(x.im.total_cmp(&y.im)));
    Ok(ev)
}

/// Reduces `a` (rows) to upper Hessenberg form in place by Gaussian
/// elimination with partial pivoting (similarity transforms; the part below
/// the subdiagonal is zeroed).
fn hessenberg(a: &mut [Vec<f64>]) {
    let n = a.len();
    for m in 1..n.saturating_sub(1) {
        let (mut x, mut i) = (0.0_f64, m);
        for j in m..n {
            if a[j][m - 1].abs() > x.abs() {
                (x, i) = (a[j][m - 1], j);
            }
        }
        if i != m {
            a.swap(i, m);
            for row in a.iter_mut() {
                row.swap(i, m);
            }
        }
        if x != 0.0 {
            for i in m + 1..n {
                let mut y = a[i][m - 1];
                if y != 0.0 {
                    y /= x;
                    a[i][m - 1] = y;
                    for j in m..n {
                        a[i][j] -= y * a[m][j];
                    }
                    for row in a.iter_mut() {
                        row[m] += y * row[i];
                    }
                }
            }
        }
    }
    for (i, row) in a.iter_mut().enumerate() {
        for v in row.iter_mut().take(i.saturating_sub(1)) {
            *v = 0.0;
        }
    }
}

/// Eigenvalues of the upper Hessenberg `a` (destroyed) by the double-shift
/// QR iteration; None if a root takes more than 60 iterations.
#[allow(clippy::many_single_char_names)]
fn hqr(a: &mut [Vec<f64>]) -> Option<Vec<Complex<f64>>> {
    let n = a.len() as isize;
    let mut out = vec![Complex::new(0.0, 0.0); n as usize];
    let sign = |a: f64, b: f64| if b >= 0.0 { a.abs() } else { -a.abs() };
    let mut anorm = 0.0;
    for i in 0..n as usize {
        for j in i.saturating_sub(1)..n as usize {
            anorm += a[i][j].abs();
        }
    }
    let mut nn = n - 1;
    let mut t = 0.0;
    macro_rules! a {
        ($i:expr, $j:expr) => {
            a[($i) as usize][($j) as usize]
        };
    }
    while nn >= 0 {
        let mut its = 0;
        loop {
            let mut l = nn;
            while l >= 1 {
                let mut s = a!(l - 1, l - 1).abs() + a!(l, l).abs();
                if s == 0.0 {
                    s = anorm;
                }
                if a!(l, l - 1).abs() + s == s {
                    a!(l, l - 1) = 0.0;
                    break;
                }
                l -= 1;
            }
            let mut x = a!(nn, nn);
            if l == nn {
                out[nn as usize] = Complex::new(x + t, 0.0);
                nn -= 1;
                break;
            }
            let mut y = a!(nn - 1, nn - 1);
            let mut w = a!(nn, nn - 1) * a!(nn - 1, nn);
            if l == nn - 1 {
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let z = q.abs().sqrt();
                x += t;
                if q >= 0.0 {
                    let z = p + sign(z, p);
                    let lo = if z != 0.0 { x - w / z } else { x + z };
                    out[(nn - 1) as usize] = Complex::new(x + z, 0.0);
                    out[nn as usize] = Complex::new(lo, 0.0);
                } else {
                    out[(nn - 1) as usize] = Complex::new(x + p, -z);
                    out[nn as usize] = Complex::new(x + p, z);
                }
                nn -= 2;
                break;
            }
            if its == 60 {
                return None;
            }
            if its > 0 && its % 10 == 0 {
                // Exceptional shift.
                t += x;
                for i in 0..=nn {
                    a!(i, i) -= x;
                }
                let s = a!(nn, nn - 1).abs() + a!(nn - 1, nn - 2).abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            its += 1;
            let (mut p, mut q, mut r, mut z);
            let mut m = nn - 2;
            loop {
                z = a!(m, m);
                r = x - z;
                let s = y - z;
                p = (r * s - w) / a!(m + 1, m) + a!(m, m + 1);
                q = a!(m + 1, m + 1) - z - r - s;
                r = a!(m + 2, m + 1);
                let s = p.abs() + q.abs() + r.abs();
                p /= s;
                q /= s;
                r /= s;
                if m == l {
                    break;
                }
                let u = a!(m, m - 1).abs() * (q.abs() + r.abs());
                let v = p.abs() * (a!(m - 1, m - 1).abs() + z.abs() + a!(m + 1, m + 1).abs());
                if u + v == v {
                    break;
                }
                m -= 1;
            }
            for i in m + 2..=nn {
                a!(i, i - 2) = 0.0;
                if i != m + 2 {
                    a!(i, i - 3) = 0.0;
                }
            }
            let mut k = m;
            while k < nn {
                if k != m {
                    p = a!(k, k - 1);
                    q = a!(k + 1, k - 1);
                    r = if k != nn - 1 { a!(k + 2, k - 1) } else { 0.0 };
                    x = p.abs() + q.abs() + r.abs();
                    if x != 0.0 {
                        p /= x;
                        q /= x;
                        r /= x;
                    }
                }
                let s = sign((p * p + q * q + r * r).sqrt(), p);
                if s != 0.0 {
                    if k == m {
                        if l != m {
                            a!(k, k - 1) = -a!(k, k - 1);
                        }
                    } else {
                        a!(k, k - 1) = -s * x;
                    }
                    p += s;
                    x = p / s;
                    y = q / s;
                    z = r / s;
                    q /= p;
                    r /= p;
                    for j in k..=nn {
                        let mut pp = a!(k, j) + q * a!(k + 1, j);
                        if k != nn - 1 {
                            pp += r * a!(k + 2, j);
                            a!(k + 2, j) -= pp * z;
                        }
                        a!(k + 1, j) -= pp * y;
                        a!(k, j) -= pp * x;
                    }
                    let mmin = if nn < k + 3 { nn } else { k + 3 };
                    for i in l..=mmin {
                        let mut pp = x * a!(i, k) + y * a!(i, k + 1);
                        if k != nn - 1 {
                            pp += z * a!(i, k + 2);
                            a!(i, k + 2) -= pp * r;
                        }
                        a!(i, k + 1) -= pp * q;
                        a!(i, k) -= pp;
                    }
                }
                k += 1;
            }
        }
    }
    Some(out)
}

/// An eigenvector of `a` for eigenvalue `lambda` by inverse iteration (three
/// solves with a shift a hair off λ), unit 2-norm.
pub fn eigenvector(a: &DMatrix<f64>, lambda: Complex<f64>) -> Result<DVector<Complex<f64>>, LinearError> {
    let n = a.nrows();
    let shift = lambda + Complex::new(1e-10, 1e-10) * (lambda.norm() + 1e-6);
    let mut m: DMatrix<Complex<f64>> = a.map(|v| Complex::new(v, 0.0));
    for i in 0..n {
        m[(i, i)] -= shift;
    }
    let lu = m.lu();
    // A start with every component, not a special vector.
    let mut v = DVector::from_fn(n, |i, _| Complex::new(1.0 + 0.1 * (i as f64).sin(), 0.3 * (i as f64).cos()));
    for _ in 0..3 {
        if !lu.solve_mut(&mut v) {
            return Err(LinearError(format!("inverse iteration at λ = {lambda}: singular shifted matrix")));
        }
        let nv = v.norm();
        if !(nv.is_finite() && nv > 0.0) {
            return Err(LinearError(format!("inverse iteration at λ = {lambda} failed")));
        }
        v /= Complex::new(nv, 0.0);
    }
    Ok(v)
}

/// A group of nodes whose motion a mode's description names, with the
/// frame its direction is told in.
#[derive(Debug, Clone, Serialize)]
pub struct Group {
    /// Its name (`payload`, `tether 1`, …).
    pub name: String,
    /// Three orthonormal axes.
    pub axes: [[f64; 3]; 3],
    /// Their names (`x`, `axial`, `normal`, …).
    pub axis_names: [String; 3],
}

impl Group {
    /// A group told in the global axes x, y, z.
    pub fn global(name: &str) -> Self {
        Self { name: name.into(), axes: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], axis_names: ["x".into(), "y".into(), "z".into()] }
    }
}

/// The modes of `ss` (a model of `model`) with ω_n ≤ `max_omega_rad_s`
/// (eigenvectors are computed for those only); free node i belongs to
/// `groups[node_group[i]]`.
pub fn modes(ss: &StateSpace, model: &Model, node_mass_kg: &[f64], groups: &[Group], node_group: &[usize], max_omega_rad_s: f64) -> Result<Modes, LinearError> {
    let ev = eigenvalues(&ss.a)?;
    let nf = model.n_free();
    if node_group.len() != nf || node_group.iter().any(|&g| g >= groups.len()) || node_mass_kg.len() < nf {
        return Err(LinearError("every free node needs a mass and a group".into()));
    }
    let gi = node_group;
    let mut out = Vec::new();
    for &l in ev.iter().filter(|l| l.im >= 0.0 && l.norm() <= max_omega_rad_s) {
        let v = eigenvector(&ss.a, l)?;
        // Displacement of every node, by component.
        let mut x = vec![[Complex::new(0.0, 0.0); 3]; nf];
        for (k, &si) in ss.state_index.iter().enumerate() {
            if si < 3 * nf {
                x[si % nf][si / nf] = v[k];
            }
        }
        let mut e = vec![[0.0; 3]; groups.len()];
        for i in 0..nf {
            let ax = &groups[gi[i]].axes;
            for (c, a) in ax.iter().enumerate() {
                let along = x[i][0] * a[0] + x[i][1] * a[1] + x[i][2] * a[2];
                e[gi[i]][c] += node_mass_kg[i] * along.norm_sqr();
            }
        }
        let total: f64 = e.iter().flatten().sum();
        let energy_share: Vec<f64> = e.iter().map(|g| g.iter().sum::<f64>() / total.max(f64::MIN_POSITIVE)).collect();
        let direction: Vec<[f64; 3]> = e
            .iter()
            .map(|g| {
                let s: f64 = g.iter().sum();
                if s > 0.0 { g.map(|c| c / s) } else { [0.0; 3] }
            })
            .collect();
        let amax = x.iter().flatten().map(|c| c.norm()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
        let node_amplitude: Vec<[f64; 3]> = x.iter().map(|n| n.map(|c| c.norm() / amax)).collect();
        let mn = model.measured_node;
        let measured_amplitude = if mn < nf {
            groups[gi[mn]].axes.map(|a| (x[mn][0] * a[0] + x[mn][1] * a[1] + x[mn][2] * a[2]).norm() / amax)
        } else {
            [0.0; 3]
        };
        let wn = l.norm();
        let description = describe(groups, &energy_share, &direction);
        out.push(Mode {
            re: l.re,
            im: l.im,
            omega_n_rad_s: wn,
            frequency_hz: l.im / (2.0 * std::f64::consts::PI),
            damping_ratio: if wn > 0.0 { -l.re / wn } else { 0.0 },
            energy_share,
            direction,
            node_amplitude,
            measured_amplitude,
            description,
        });
    }
    Ok(Modes { groups: groups.iter().map(|g| g.name.clone()).collect(), modes: out, eigenvalues: ev.iter().map(|l| [l.re, l.im]).collect() })
}

/// "aerostat y (0.71), payload y (0.20)": the groups holding most of the
/// kinetic energy, each with its main axis.
fn describe(groups: &[Group], share: &[f64], direction: &[[f64; 3]]) -> String {
    let mut order: Vec<usize> = (0..groups.len()).collect();
    order.sort_by(|&a, &b| share[b].total_cmp(&share[a]));
    let axis = |g: &Group, d: &[f64; 3]| {
        let k = (0..3).max_by(|&a, &b| d[a].total_cmp(&d[b])).unwrap();
        let name = &g.axis_names[k];
        if d[k] > 0.8 { name.to_string() } else { format!("{name} {:.0}%", 100.0 * d[k]) }
    };
    let mut parts = Vec::new();
    let mut acc = 0.0;
    for &g in &order {
        if acc > 0.8 || parts.len() == 3 || share[g] < 0.05 {
            break;
        }
        parts.push(format!("{} {} ({:.2})", groups[g].name, axis(&groups[g], &direction[g]), share[g]));
        acc += share[g];
    }
    parts.join(", ")
}

/// Each free node's inertia at the operating point [kg]: its lumped mass
/// (bodies, cable shares at the current lengths) plus its added mass.
pub fn node_masses(plant: &mut crate::plant::Plant, y: &[f64]) -> Vec<f64> {
    let mut dy = vec![0.0; y.len()];
    let t = plant.payout_t_s;
    plant.rhs().evaluate(t, y, &mut dy);
    plant.ws.mass[..plant.model.n_free()].to_vec()
}

/// Modal assurance criterion |φ₁ᴴφ₂|² / (|φ₁|²|φ₂|²) of two modes' node
/// amplitudes (magnitudes only: enough to follow a mode over a sweep).
pub fn mac(a: &Mode, b: &Mode) -> f64 {
    let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
    for (x, y) in a.node_amplitude.iter().zip(&b.node_amplitude) {
        for c in 0..3 {
            ab += x[c] * y[c];
            aa += x[c] * x[c];
            bb += y[c] * y[c];
        }
    }
    ab * ab / (aa * bb).max(f64::MIN_POSITIVE)
}
