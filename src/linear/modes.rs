//! Modes of a linear model: eigenvalues of A (real Schur form by nalgebra's
//! Francis QR, after a diagonal balancing), eigenvectors by inverse
//! iteration on A − λI in complex arithmetic (nalgebra 0.33 has no general
//! eigenvector routine for nonsymmetric matrices), and what moves in each:
//! the share of each group of nodes in the mode's kinetic energy and its
//! direction.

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

/// Every eigenvalue of `a`, by increasing modulus.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, LinearError> {
    if a.iter().any(|v| !v.is_finite()) {
        return Err(LinearError("A holds non-finite entries".into()));
    }
    let (ab, _) = balance(a.clone());
    let n = ab.nrows();
    let schur = nalgebra::linalg::Schur::try_new(ab, 1e-15, 1000 * n.max(1)).ok_or_else(|| LinearError("the QR iteration did not converge".into()))?;
    let mut ev: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
    ev.sort_by(|x, y| x.norm().total_cmp(&y.norm()).then(x.im.total_cmp(&y.im)));
    Ok(ev)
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
    plant.rhs().evaluate(0.0, y, &mut dy);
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
