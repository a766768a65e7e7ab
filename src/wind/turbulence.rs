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

use crate::fastmath::{self, Arith, Plain};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::OnceLock;

/// Number of sinusoids per component.
pub const COMPONENTS: usize = 50;
/// Sinusoids per component padded to whole 4-lane vectors (the pad has zero amplitude).
const PADDED: usize = COMPONENTS.div_ceil(4) * 4;
/// Vectors of 4 bands.
const CHUNKS: usize = PADDED / 4;
/// The padding goes before the first band, among the longest waves, which
/// are sampled most rarely.
const OFFSET: usize = PADDED - COMPONENTS;
/// Per-band data laid out chunk by chunk: `[chunk][4·component + lane]`, so a
/// run of bands of all three components is one contiguous, fixed-size map.
type Lanes = [[f64; 12]; CHUNKS];

/// `value(c, i)` of every band `i` of every component `c`, laid out in [`Lanes`].
fn laid_out(value: &dyn Fn(usize, usize) -> f64) -> Lanes {
    let mut l = [[0.0; 12]; CHUNKS];
    for c in 0..3 {
        for i in 0..COMPONENTS {
            let (j, m) = lane(c, i);
            l[j][m] = value(c, i);
        }
    }
    l
}

/// The amplitude table's row under height `h` [m] and the fraction to the next.
#[inline(always)]
fn table_row(h: f64) -> (usize, f64) {
    let hc = h.clamp(0.0, TABLE_TOP_M - 1e-9) / TABLE_DH_M;
    let k = hc as usize;
    (k, hc - k as f64)
}

/// Where band `i` of component `c` sits in [`Lanes`].
#[inline(always)]
fn lane(c: usize, i: usize) -> (usize, usize) {
    ((i + OFFSET) / 4, 4 * c + (i + OFFSET) % 4)
}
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
    /// a_i(h) on the height grid at h = k·5 m, laid out in [`Lanes`] (zero in
    /// the padding, which comes first); each row made when first needed
    /// (a run visits a quarter of the 401 rows, and a row is 150 powers).
    table: Vec<OnceLock<Lanes>>,
    /// `table[k + 1] − table[k]`, for the interpolation, made likewise.
    slope: Vec<OnceLock<Lanes>>,
    /// Band widths ΔΩ_i [rad/m] and the gradient height [m], for the rows.
    width: [f64; COMPONENTS],
    gradient_height_m: f64,
    /// `omega` and `phase` laid out in [`Lanes`], padding first.
    omega_p: Lanes,
    phase_p: Lanes,
    /// Bands (of 4) sampled together, each with its interval as a multiple
    /// of the finest, from the longest waves to the shortest.
    groups: Vec<BandGroup>,
}

/// A run of bands sampled on a common time grid.
#[derive(Debug, Clone, PartialEq)]
pub struct BandGroup {
    /// Its vectors of 4 bands (indices into the chunk layout).
    pub chunks: std::ops::Range<usize>,
    /// Sampling interval as a multiple of the finest one: a power of 4 such
    /// that the group's highest wave number times it is at most the field's
    /// highest, so every band turns by at most as much phase per interval
    /// as the shortest wave does over the finest one.
    pub multiple: u32,
}

/// Upper edge of every band [rad/m] (they do not depend on the seed).
fn band_edges() -> [f64; COMPONENTS] {
    bands().map(|(lo, dw)| lo + dw)
}

/// Lower edge and width of every band [rad/m]: Ω_0 = ΔΩ_0 = 1e-4 rad/m, ΔΩ growing ×1.2.
fn bands() -> [(f64, f64); COMPONENTS] {
    let (mut lo, mut dw) = (1e-4, 1e-4);
    std::array::from_fn(|_| {
        let band = (lo, dw);
        lo += dw;
        dw *= 1.2;
        band
    })
}

/// Groups of whole vectors of bands; see [`BandGroup::multiple`].
fn band_groups() -> Vec<BandGroup> {
    let edges = band_edges();
    let top = edges[COMPONENTS - 1];
    let mut groups = Vec::new();
    let mut start = 0;
    // Coarsest first: a band goes to the largest multiple it allows, rounded
    // down to a whole vector (a finer grid than needed is always safe).
    for multiple in [64u32, 16, 4] {
        let fits = edges.iter().take_while(|&&e| e * multiple as f64 <= top).count();
        let end = ((fits + OFFSET) / 4).max(start);
        if end > start {
            groups.push(BandGroup { chunks: start..end, multiple });
            start = end;
        }
    }
    groups.push(BandGroup { chunks: start..CHUNKS, multiple: 1 });
    groups
}

impl GustField {
    /// Draws the wave numbers and phases from `seed` and tabulates the amplitudes.
    pub fn new(seed: u64, gradient_height_m: f64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut omega = [[0.0; COMPONENTS]; 3];
        let mut phase = [[0.0; COMPONENTS]; 3];
        let bands = bands();
        for c in 0..3 {
            for (i, &(lo, dw)) in bands.iter().enumerate() {
                omega[c][i] = lo + dw * rng.gen_range(0.0..1.0);
                phase[c][i] = std::f64::consts::TAU * rng.gen_range(0.0..1.0);
            }
        }
        let width = bands.map(|(_, dw)| dw);
        let rows = (TABLE_TOP_M / TABLE_DH_M) as usize + 1;
        let omega_p = laid_out(&|c, i| omega[c][i]);
        let phase_p = laid_out(&|c, i| phase[c][i]);
        let table = (0..rows).map(|_| OnceLock::new()).collect();
        let slope = (0..rows).map(|_| OnceLock::new()).collect();
        Self { omega, phase, table, slope, width, gradient_height_m, omega_p, phase_p, groups: band_groups() }
    }

    /// Row `k` of the amplitudes: a_i at h = k·5 m (from 1 m at the ground).
    #[inline]
    fn amplitudes(&self, k: usize) -> &Lanes {
        self.table[k].get_or_init(|| {
            let (omega, width, hg) = (&self.omega, &self.width, self.gradient_height_m);
            let h = (k as f64 * TABLE_DH_M).max(MIN_HEIGHT_M);
            laid_out(&|c, i| (2.0 * spectrum_over_u2(c, omega[c][i], h, hg) * width[i]).sqrt())
        })
    }

    /// Row `k` of the amplitudes and its slope to the next row (zero at the top).
    #[inline]
    fn rows(&self, k: usize) -> (&Lanes, &Lanes) {
        let row = self.amplitudes(k);
        let slope = self.slope[k].get_or_init(|| {
            let next = if k + 1 < self.table.len() { self.amplitudes(k + 1) } else { row };
            std::array::from_fn(|j| std::array::from_fn(|m| next[j][m] - row[j][m]))
        });
        (row, slope)
    }

    /// Dimensionless amplitudes a_i of component `c` at height `h`, interpolated.
    #[inline]
    fn amplitude(&self, c: usize, i: usize, k: usize, f: f64) -> f64 {
        let (j, m) = lane(c, i);
        let (a0, a1) = (self.amplitudes(k)[j][m], self.amplitudes(k + 1)[j][m]);
        a0 + f * (a1 - a0)
    }

    /// Gust velocity (u, v, w) divided by the local mean speed U, at distance
    /// `x` [m] along the mean wind, height `h` [m], and frozen-field travel
    /// `travel = U·t` [m].
    pub fn gust_over_u(&self, x: f64, h: f64, travel: f64) -> [f64; 3] {
        self.sums_with::<Plain>(x, h, travel)
    }

    /// [`gust_over_u`](Self::gust_over_u) with a polynomial cos (a few ulp) in
    /// interleaved partial sums, so it vectorises, and the rounding of `A`;
    /// inlined into its caller (so it takes the caller's target features).
    #[inline(always)]
    pub fn sums_with<A: Arith>(&self, x: f64, h: f64, travel: f64) -> [f64; 3] {
        let (k, f) = table_row(h);
        let s = x - travel;
        // One plain map over all 3 × PADDED terms (vectorised, with many
        // independent chains in flight), then fixed four-lane sums per component.
        let (om, ph) = (self.omega_p.as_flattened(), self.phase_p.as_flattened());
        let (a0, da) = self.rows(k);
        let (a0, da) = (a0.as_flattened(), da.as_flattened());
        let mut term = [0.0; 3 * PADDED];
        for i in 0..3 * PADDED {
            let a = a0[i] + f * da[i];
            term[i] = a * fastmath::cos::<A>(A::fma(om[i], s, ph[i]));
        }
        let mut acc = [0.0; 12];
        for chunk in term.as_chunks::<12>().0 {
            for m in 0..12 {
                acc[m] += chunk[m];
            }
        }
        std::array::from_fn(|c| (acc[4 * c] + acc[4 * c + 1]) + (acc[4 * c + 2] + acc[4 * c + 3]))
    }

    /// Bands sampled together and their interval multiples.
    pub fn groups(&self) -> &[BandGroup] {
        &self.groups
    }

    /// Highest wave number of the field [rad/m] (the top band's upper edge).
    pub fn max_wave_number(&self) -> f64 {
        band_edges()[COMPONENTS - 1]
    }

    /// The part of the gust over U carried by the bands of `chunks` (see
    /// [`BandGroup::chunks`]) at `s = x − travel` [m] and height `h` [m], with
    /// its derivatives: `[g; ∂g/∂s; ∂a/∂h·cos]` per component (u, v, w), i.e.
    /// Σ a cos θ, −Σ a Ω sin θ and Σ a′(h) cos θ for θ = Ω s + φ (the last is
    /// ∂g/∂h at fixed s).
    #[inline(always)]
    pub fn sample_with<A: Arith>(&self, chunks: std::ops::Range<usize>, s: f64, h: f64) -> [[f64; 3]; 3] {
        // The finer groups are 2 chunks each: a fixed count unrolls the loop
        // over the chunks, which otherwise carries the 9 partial sums as
        // scalars and shuffles them into vectors at every chunk (the same
        // operations either way).
        match chunks.len() {
            2 => self.sample_fixed::<A, 2>(chunks.start, s, h),
            _ => self.sample_any::<A>(chunks, s, h),
        }
    }

    #[inline(always)]
    fn sample_fixed<A: Arith, const N: usize>(&self, first: usize, s: f64, h: f64) -> [[f64; 3]; 3] {
        let (k, f) = table_row(h);
        fn at<const N: usize>(l: &Lanes, first: usize) -> &[[f64; 12]; N] {
            l[first..first + N].try_into().expect("N chunks")
        }
        let (row, slope) = self.rows(k);
        let (om, ph, a0, da) = (at::<N>(&self.omega_p, first), at::<N>(&self.phase_p, first), at::<N>(row, first), at::<N>(slope, first));
        let (mut val, mut d_s, mut d_a) = ([0.0; 12], [0.0; 12], [0.0; 12]);
        for j in 0..N {
            for m in 0..12 {
                let a = A::fma(f, da[j][m], a0[j][m]);
                let (cs, sn) = fastmath::sincos::<A>(A::fma(om[j][m], s, ph[j][m]));
                val[m] = A::fma(a, cs, val[m]);
                d_s[m] = A::fma(-a * om[j][m], sn, d_s[m]);
                d_a[m] = A::fma(da[j][m], cs, d_a[m]);
            }
        }
        let sum = |v: &[f64; 12]| std::array::from_fn(|c| (v[4 * c] + v[4 * c + 1]) + (v[4 * c + 2] + v[4 * c + 3]));
        let per_m = 1.0 / TABLE_DH_M;
        [sum(&val), sum(&d_s), sum(&d_a).map(|v: f64| v * per_m)]
    }

    #[inline(always)]
    fn sample_any<A: Arith>(&self, chunks: std::ops::Range<usize>, s: f64, h: f64) -> [[f64; 3]; 3] {
        let (k, f) = table_row(h);
        let (om, ph) = (&self.omega_p[chunks.clone()], &self.phase_p[chunks.clone()]);
        let (a0, da) = self.rows(k);
        let (a0, da) = (&a0[chunks.clone()], &da[chunks]);
        // A fixed map of 12 lanes (4 bands × 3 components) per chunk, so it
        // vectorises, into lane-wise partial sums.
        let (mut val, mut d_s, mut d_a) = ([0.0; 12], [0.0; 12], [0.0; 12]);
        let mut chunk = |om: &[f64; 12], ph: &[f64; 12], a0: &[f64; 12], da: &[f64; 12]| {
            for m in 0..12 {
                let a = A::fma(f, da[m], a0[m]);
                let (cs, sn) = fastmath::sincos::<A>(A::fma(om[m], s, ph[m]));
                val[m] = A::fma(a, cs, val[m]);
                d_s[m] = A::fma(-a * om[m], sn, d_s[m]);
                d_a[m] = A::fma(da[m], cs, d_a[m]);
            }
        };
        for (((om, ph), a0), da) in om.iter().zip(ph).zip(a0).zip(da) {
            chunk(om, ph, a0, da);
        }
        let sum = |v: &[f64; 12]| std::array::from_fn(|c| (v[4 * c] + v[4 * c + 1]) + (v[4 * c + 2] + v[4 * c + 3]));
        let per_m = 1.0 / TABLE_DH_M;
        [sum(&val), sum(&d_s), sum(&d_a).map(|v: f64| v * per_m)]
    }

    /// The plain definition (libm cos, one running sum): the reference the
    /// vectorised sums are checked against.
    pub fn gust_over_u_libm(&self, x: f64, h: f64, travel: f64) -> [f64; 3] {
        let (k, f) = table_row(h);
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
