//! Von Kármán turbulence as a sum of 50 sinusoids per component (paper's
//! procedure, with the corrected exponents and one-sided spectra of the notes):
//!
//! v_g(x, t) = U Σ a_i(h) cos(Ω_i (x − U t) + φ_i),  a_i = sqrt(2 Φ(Ω_i)/U² ΔΩ_i),
//!
//! with Ω_i drawn in geometric bands (Ω_0 = ΔΩ_0 = 1e-4 rad/m, ΔΩ growing ×1.2)
//! and φ_i in [0, 2π) from a seeded ChaCha8 generator (portable: the same seed
//! gives the same gusts on any machine). Components: u along the mean wind,
//! v across it (horizontal), w vertical.
//!
//! The dimensionless amplitudes a_i depend on height through σ/U and L; they are
//! tabulated once on a 5 m grid (kinks of the intensity and scale laws at 300 m
//! and 400 m lie on grid points) and interpolated linearly.

use crate::fastmath::{self, Arith, Fused, Plain};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Number of sinusoids per component.
pub const COMPONENTS: usize = 50;
/// Sinusoids per component padded to whole 4-lane vectors (the pad has zero amplitude).
const PADDED: usize = COMPONENTS.div_ceil(4) * 4;
/// von Kármán constant a.
pub const A_VK: f64 = 1.339;
const TABLE_DH_M: f64 = 5.0;
const TABLE_TOP_M: f64 = 2000.0;
/// Heights below this use its statistics (the laws degenerate at the ground).
const MIN_HEIGHT_M: f64 = 1.0;

/// Turbulence intensity σ_u/U at height h.
pub fn intensity_u(h: f64) -> f64 {
    if h >= 300.0 { 0.1 } else { 0.1 + 4.328e-9 * (300.0 - h).powi(3) }
}

/// Ratios σ_v/σ_u and σ_w/σ_u at height h.
pub fn ratio_vw(h: f64) -> (f64, f64) {
    if h >= 300.0 { (1.0, 1.0) } else { (0.7 + h / 1000.0, 0.25 + h / 400.0) }
}

/// Scale lengths L_u, L_v, L_w [m] at height h, gradient height h_g.
pub fn scales(h: f64, h_g: f64) -> [f64; 3] {
    let r = h / h_g;
    let lw = if h <= 400.0 { 0.35 * h } else { 140.0 };
    [280.0 * r.powf(0.35), 140.0 * r.powf(0.48), lw]
}

/// One-sided von Kármán spectrum divided by U² [m/rad] of component `c`
/// (0 = u, 1 = v, 2 = w) at wave number Ω [rad/m] and height h.
pub fn spectrum_over_u2(c: usize, omega: f64, h: f64, h_g: f64) -> f64 {
    let iu = intensity_u(h);
    let (rv, rw) = ratio_vw(h);
    let l = scales(h, h_g)[c];
    let x2 = (A_VK * l * omega).powi(2);
    match c {
        0 => iu * iu * (2.0 * l / std::f64::consts::PI) / (1.0 + x2).powf(5.0 / 6.0),
        _ => {
            let s = if c == 1 { iu * rv } else { iu * rw };
            s * s * (l / std::f64::consts::PI) * (1.0 + 8.0 / 3.0 * x2) / (1.0 + x2).powf(11.0 / 6.0)
        }
    }
}

/// Variance over U² of component `c` at height h: (σ_c/U)².
pub fn variance_over_u2(c: usize, h: f64) -> f64 {
    let iu = intensity_u(h);
    let (rv, rw) = ratio_vw(h);
    let r = [1.0, rv, rw][c];
    (iu * r).powi(2)
}

/// A seeded, frozen gust field.
#[derive(Debug, Clone)]
pub struct GustField {
    /// Wave numbers Ω_i [rad/m], per component.
    pub omega: [[f64; COMPONENTS]; 3],
    /// Phases φ_i [rad], per component.
    pub phase: [[f64; COMPONENTS]; 3],
    /// a_i(h) on the height grid: `table[k][c][i]` at h = k·5 m (zero past COMPONENTS).
    table: Vec<[[f64; PADDED]; 3]>,
    /// `table[k + 1] − table[k]`, for the interpolation.
    slope: Vec<[[f64; PADDED]; 3]>,
    /// `omega` and `phase` padded to PADDED.
    omega_p: [[f64; PADDED]; 3],
    phase_p: [[f64; PADDED]; 3],
}

impl GustField {
    /// Draws the wave numbers and phases from `seed` and tabulates the amplitudes.
    pub fn new(seed: u64, gradient_height_m: f64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut omega = [[0.0; COMPONENTS]; 3];
        let mut phase = [[0.0; COMPONENTS]; 3];
        let mut width = [0.0; COMPONENTS];
        for c in 0..3 {
            let (mut lo, mut dw) = (1e-4, 1e-4);
            for i in 0..COMPONENTS {
                omega[c][i] = lo + dw * rng.gen_range(0.0..1.0);
                phase[c][i] = std::f64::consts::TAU * rng.gen_range(0.0..1.0);
                width[i] = dw;
                lo += dw;
                dw *= 1.2;
            }
        }
        let rows = (TABLE_TOP_M / TABLE_DH_M) as usize + 1;
        let table: Vec<[[f64; PADDED]; 3]> = (0..rows)
            .map(|k| {
                let h = (k as f64 * TABLE_DH_M).max(MIN_HEIGHT_M);
                let mut row = [[0.0; PADDED]; 3];
                for c in 0..3 {
                    for i in 0..COMPONENTS {
                        row[c][i] = (2.0 * spectrum_over_u2(c, omega[c][i], h, gradient_height_m) * width[i]).sqrt();
                    }
                }
                row
            })
            .collect();
        let (mut omega_p, mut phase_p) = ([[0.0; PADDED]; 3], [[0.0; PADDED]; 3]);
        for c in 0..3 {
            omega_p[c][..COMPONENTS].copy_from_slice(&omega[c]);
            phase_p[c][..COMPONENTS].copy_from_slice(&phase[c]);
        }
        let slope = (0..table.len())
            .map(|k| {
                let next = table.get(k + 1).unwrap_or(&table[k]);
                let mut d = [[0.0; PADDED]; 3];
                for c in 0..3 {
                    for i in 0..PADDED {
                        d[c][i] = next[c][i] - table[k][c][i];
                    }
                }
                d
            })
            .collect();
        Self { omega, phase, table, slope, omega_p, phase_p }
    }

    /// Dimensionless amplitudes a_i of component `c` at height `h`, interpolated.
    #[inline]
    fn amplitude(&self, c: usize, i: usize, k: usize, f: f64) -> f64 {
        let a0 = self.table[k][c][i];
        let a1 = self.table[k + 1][c][i];
        a0 + f * (a1 - a0)
    }

    /// Gust velocity (u, v, w) divided by the local mean speed U, at distance
    /// `x` [m] along the mean wind, height `h` [m], and frozen-field travel
    /// `travel = U·t` [m].
    pub fn gust_over_u(&self, x: f64, h: f64, travel: f64) -> [f64; 3] {
        self.gust_over_u_simd(x, h, travel, true)
    }

    /// [`gust_over_u`](Self::gust_over_u) with a polynomial cos (a few ulp) in
    /// four interleaved partial sums, so it vectorises; `simd` asks for the
    /// AVX2+FMA build, taken only when the CPU has it.
    pub fn gust_over_u_simd(&self, x: f64, h: f64, travel: f64, simd: bool) -> [f64; 3] {
        #[cfg(target_arch = "x86_64")]
        if simd && fastmath::avx2_fma() {
            // SAFETY: the CPU supports AVX2 and FMA (checked just above).
            return unsafe { self.sums_avx2_fma(x, h, travel) };
        }
        let _ = simd;
        self.sums_with::<Plain>(x, h, travel)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn sums_avx2_fma(&self, x: f64, h: f64, travel: f64) -> [f64; 3] {
        self.sums_with::<Fused>(x, h, travel)
    }

    /// [`gust_over_u_simd`](Self::gust_over_u_simd) with the rounding of `A`,
    /// inlined into its caller (so it takes the caller's target features).
    #[inline(always)]
    pub fn sums_with<A: Arith>(&self, x: f64, h: f64, travel: f64) -> [f64; 3] {
        let hc = h.clamp(0.0, TABLE_TOP_M - 1e-9) / TABLE_DH_M;
        let k = hc as usize;
        let f = hc - k as f64;
        let s = x - travel;
        // One plain map over all 3 × PADDED terms (vectorised, with many
        // independent chains in flight), then a fixed four-lane sum per component.
        let (om, ph) = (self.omega_p.as_flattened(), self.phase_p.as_flattened());
        let (a0, da) = (self.table[k].as_flattened(), self.slope[k].as_flattened());
        let mut term = [0.0; 3 * PADDED];
        for i in 0..3 * PADDED {
            let a = a0[i] + f * da[i];
            term[i] = a * fastmath::cos::<A>(A::fma(om[i], s, ph[i]));
        }
        let mut out = [0.0; 3];
        for (o, comp) in out.iter_mut().zip(term.chunks_exact(PADDED)) {
            let mut acc = [0.0; 4];
            for chunk in comp.chunks_exact(4) {
                for j in 0..4 {
                    acc[j] += chunk[j];
                }
            }
            *o = (acc[0] + acc[1]) + (acc[2] + acc[3]);
        }
        out
    }

    /// The plain definition (libm cos, one running sum): the reference the
    /// vectorised sums are checked against.
    pub fn gust_over_u_libm(&self, x: f64, h: f64, travel: f64) -> [f64; 3] {
        let hc = h.clamp(0.0, TABLE_TOP_M - 1e-9) / TABLE_DH_M;
        let k = hc as usize;
        let f = hc - k as f64;
        let s = x - travel;
        let mut out = [0.0; 3];
        for (c, o) in out.iter_mut().enumerate() {
            let mut sum = 0.0;
            for i in 0..COMPONENTS {
                sum += self.amplitude(c, i, k, f) * (self.omega[c][i] * s + self.phase[c][i]).cos();
            }
            *o = sum;
        }
        out
    }
}
