//! Branch-free polynomial elementary functions for the hot loops (element
//! drag, mean wind profile, gust sums), so those loops carry no libm call and
//! the compiler can vectorise them. Each is accurate to a few ulp over the
//! range it is used on (checked against libm in the tests below); none is a
//! coarse approximation.
//!
//! The arithmetic is generic over [`Arith`]: [`Plain`] (separate multiply and
//! add, the portable baseline) or [`Fused`] (fused multiply-add, only inside
//! functions compiled with `#[target_feature(enable = "avx2,fma")]` (or
//! AVX-512) and called after [`Simd::cpu`] said so). The two differ by
//! rounding only.
// The polynomial coefficients are kept as derived, digits past f64 included.
#![allow(clippy::excessive_precision)]

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use std::sync::OnceLock;

/// How `a·b + c` is rounded.
pub trait Arith {
    /// a·b + c.
    fn fma(a: f64, b: f64, c: f64) -> f64;
}

/// Two roundings: portable, and what libm-free baseline code computes.
#[derive(Debug, Clone, Copy)]
pub struct Plain;

/// One rounding (hardware FMA): use only under `target_feature(enable = "fma")`,
/// where `mul_add` is one instruction instead of a slow software call.
#[derive(Debug, Clone, Copy)]
pub struct Fused;

impl Arith for Plain {
    #[inline(always)]
    fn fma(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
}

impl Arith for Fused {
    #[inline(always)]
    fn fma(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}

/// Instruction-set level of the hot loops, lowest first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Simd {
    /// Portable x86-64 (SSE2) or other architecture; separate multiply and add.
    Baseline,
    /// AVX2 with FMA.
    Avx2Fma,
    /// AVX-512F (with AVX2 and FMA): the same arithmetic as `Avx2Fma`, 8 lanes.
    Avx512,
}

/// The environment variable that caps the level ([`Simd::detect`]): `avx2`
/// runs the AVX2+FMA build on an AVX-512 machine, `baseline` the portable
/// one (`avx512`: no cap). Read at every instantiation of a simulator.
pub const SIMD_ENV: &str = "TETHERED_AEROSTAT_SIMD";

impl Simd {
    /// The level a new simulator runs: the best this CPU has, capped by
    /// [`SIMD_ENV`] when that is set to a known level (an unknown value is
    /// no cap: [`Simd::requested`] says why).
    pub fn detect() -> Simd {
        match Simd::requested() {
            Ok(Some(cap)) => cap.usable(),
            _ => Simd::cpu(),
        }
    }

    /// The best level this CPU runs (detected once).
    pub fn cpu() -> Simd {
        if avx512() {
            Simd::Avx512
        } else if avx2_fma() {
            Simd::Avx2Fma
        } else {
            Simd::Baseline
        }
    }

    /// The cap [`SIMD_ENV`] asks for now: none when unset or empty, an
    /// error naming the accepted values when it is set to anything else.
    pub fn requested() -> Result<Option<Simd>, String> {
        match std::env::var(SIMD_ENV) {
            Err(std::env::VarError::NotPresent) => Ok(None),
            Err(std::env::VarError::NotUnicode(v)) => Err(format!("{SIMD_ENV}={v:?}: not one of baseline, avx2, avx512; ignored")),
            Ok(v) if v.trim().is_empty() => Ok(None),
            Ok(v) => Simd::parse(&v).map(Some).ok_or_else(|| format!("{SIMD_ENV}={v:?}: not one of baseline, avx2, avx512; ignored")),
        }
    }

    /// A level by name: `baseline`, `avx2` (or `avx2_fma`), `avx512` (any case).
    pub fn parse(name: &str) -> Option<Simd> {
        match name.trim().to_ascii_lowercase().as_str() {
            "baseline" => Some(Simd::Baseline),
            "avx2" | "avx2_fma" | "avx2fma" => Some(Simd::Avx2Fma),
            "avx512" | "avx512f" => Some(Simd::Avx512),
            _ => None,
        }
    }

    /// The level's name as [`Simd::parse`] reads it.
    pub fn name(self) -> &'static str {
        match self {
            Simd::Baseline => "baseline",
            Simd::Avx2Fma => "avx2",
            Simd::Avx512 => "avx512",
        }
    }

    /// This level, lowered to what the CPU runs.
    pub fn usable(self) -> Simd {
        self.min(Simd::cpu())
    }
}

/// Runs `f` inside a function compiled for `simd` lowered to what the CPU
/// runs (AVX-512F, AVX2+FMA or the baseline). Give the closure
/// `#[inline(always)]`: its body, and what it inlines, then takes that
/// level's vectors. For loops whose results do not depend on the level
/// (Rust contracts no multiply and add into an FMA by itself).
#[inline(always)]
pub fn at_level<R>(simd: Simd, f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    unsafe fn avx512<R>(f: impl FnOnce() -> R) -> R {
        f()
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn avx2_fma<R>(f: impl FnOnce() -> R) -> R {
        f()
    }
    match simd.usable() {
        // SAFETY: `usable` keeps only levels the CPU supports.
        #[cfg(target_arch = "x86_64")]
        Simd::Avx512 => unsafe { avx512(f) },
        // SAFETY: as above.
        #[cfg(target_arch = "x86_64")]
        Simd::Avx2Fma => unsafe { avx2_fma(f) },
        _ => f(),
    }
}

/// Runs `$body` over `0..len` in chunks of `$w` = 8, then 4, then 1
/// elements from `$j`: a chain run is a few elements long, too short for
/// the compiler's vector loops (their unrolled width is 32 under AVX-512),
/// but a chunk of a width known at compile time becomes whole vectors. (A
/// macro, not a closure: a closure would not take the caller's target
/// features.)
macro_rules! in_chunks {
    ($len:expr, |$j:ident, $w:ident| $body:expr) => {{
        let len: usize = $len;
        let mut $j = 0;
        while len - $j >= 8 {
            {
                const $w: usize = 8;
                $body;
            }
            $j += 8;
        }
        if len - $j >= 4 {
            const $w: usize = 4;
            $body;
            $j += 4;
        }
        while $j < len {
            const $w: usize = 1;
            $body;
            $j += 1;
        }
    }};
}
pub(crate) use in_chunks;

/// Runs the pure map `$body` over `0..len` in chunks of `$w` = 8 from
/// `$j`, the last one ending at `len` (so that it overlaps the one before
/// unless `len` is a multiple of 8: a pure map writes the same values
/// twice); under 8, as [`in_chunks`]. Only for maps whose outputs at each
/// index depend on the inputs at that index alone, none of them an output.
macro_rules! map_chunks {
    ($len:expr, |$j:ident, $w:ident| $body:expr) => {{
        let len: usize = $len;
        if len >= 8 {
            let mut $j = 0;
            loop {
                {
                    const $w: usize = 8;
                    $body;
                }
                if $j + 8 == len {
                    break;
                }
                $j = ($j + 8).min(len - 8);
            }
        } else {
            $crate::fastmath::in_chunks!(len, |$j, $w| $body);
        }
    }};
}
pub(crate) use map_chunks;

/// True when this CPU runs AVX2 and FMA (detected once).
pub fn avx2_fma() -> bool {
    static HAS: OnceLock<bool> = OnceLock::new();
    *HAS.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        {
            is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma")
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    })
}

/// True when this CPU also runs AVX-512F (detected once): the gust sums,
/// 150 independent terms per node, take 8-wide vectors there.
pub fn avx512() -> bool {
    static HAS: OnceLock<bool> = OnceLock::new();
    *HAS.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        {
            avx2_fma() && is_x86_feature_detected!("avx512f")
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    })
}

/// 1.5·2⁵²: adding and subtracting it rounds to the nearest integer.
const ROUND: f64 = 6_755_399_441_055_744.0;
/// 2⁵²: an integer n in [0, 2⁵²) added to it sits in the low mantissa bits.
const TWO52: f64 = 4_503_599_627_370_496.0;
const TWO52_BITS: u64 = 0x4330_0000_0000_0000;

/// Horner evaluation of Σ c[i]·x^(n−1−i) (highest power first).
#[inline(always)]
fn horner<A: Arith, const N: usize>(x: f64, c: &[f64; N]) -> f64 {
    let mut p = c[0];
    for &ci in &c[1..] {
        p = A::fma(p, x, ci);
    }
    p
}

/// Cephes' atan rational approximation P(z)/Q(z) on |x| ≤ 0.66 (Q monic).
const ATAN_P: [f64; 5] = [-8.750608600031904122785e-1, -1.615753718733365076637e1, -7.500855792314704667340e1, -1.228866684490136173410e2, -6.485021904942025371773e1];
const ATAN_Q: [f64; 6] = [1.0, 2.485846490142306297962e1, 1.650270098316988542046e2, 4.328810604912902668951e2, 4.853903996359136964868e2, 1.945506571482613964425e2];
/// π/2 − FRAC_PI_2 (the bits FRAC_PI_2 drops).
const PIO2_LO: f64 = 6.123233995736765886130e-17;

/// atan2(s, c) for s, c ≥ 0, not both zero: the angle in [0, π/2].
#[inline(always)]
pub fn atan2_first_quadrant<A: Arith>(s: f64, c: f64) -> f64 {
    let swap = s > c;
    let (num, den) = if swap { (c, s) } else { (s, c) };
    // t = num/den in [0, 1]; past 0.66 reduce about π/4:
    // atan t = π/4 + atan((t − 1)/(t + 1)) = π/4 + atan((num − den)/(num + den)). One division.
    let big = num > 0.66 * den;
    let x = if big { num - den } else { num } / if big { num + den } else { den };
    let z = x * x;
    let r = A::fma(x, z * horner::<A, 5>(z, &ATAN_P) / horner::<A, 6>(z, &ATAN_Q), x);
    let a = if big { FRAC_PI_4 + (r + 0.5 * PIO2_LO) } else { r };
    if swap { (FRAC_PI_2 - a) + PIO2_LO } else { a }
}

const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-1;
const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10;
const LOG2E: f64 = std::f64::consts::LOG2_E;

/// e^y for y ≥ −700 (no overflow handling: y ≤ 700).
#[inline(always)]
pub fn exp<A: Arith>(y: f64) -> f64 {
    let y = y.max(-700.0);
    let k = (y * LOG2E + ROUND) - ROUND;
    let r = A::fma(-k, LN2_LO, A::fma(-k, LN2_HI, y)); // |r| ≤ ln2/2
    // Taylor to r¹³: truncation < 5e-18 on |r| ≤ 0.347.
    const C: [f64; 14] = [
        1.0 / 6_227_020_800.0,
        1.0 / 479_001_600.0,
        1.0 / 39_916_800.0,
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
        1.0,
    ];
    let p = horner::<A, 14>(r, &C);
    // 2^k from the exponent bits (k + 1023 sits in the low mantissa of 2⁵² + k + 1023).
    let scale = f64::from_bits(((k + 1023.0 + TWO52).to_bits() - TWO52_BITS) << 52);
    p * scale
}

/// ln x for finite x ≥ 1e-300.
#[inline(always)]
pub fn ln<A: Arith>(x: f64) -> f64 {
    let x = x.max(1e-300);
    let bits = x.to_bits();
    let e_field = f64::from_bits((bits >> 52) | TWO52_BITS) - TWO52;
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000); // [1, 2)
    let high = m > std::f64::consts::SQRT_2;
    let m = if high { 0.5 * m } else { m }; // [√½, √2)
    let e = e_field - 1023.0 + if high { 1.0 } else { 0.0 };
    // ln m = 2 atanh s, s = (m − 1)/(m + 1), |s| ≤ 0.1716: series to s²³.
    let s = (m - 1.0) / (m + 1.0);
    let z = s * s;
    const C: [f64; 11] = [1.0 / 23.0, 1.0 / 21.0, 1.0 / 19.0, 1.0 / 17.0, 1.0 / 15.0, 1.0 / 13.0, 1.0 / 11.0, 1.0 / 9.0, 1.0 / 7.0, 1.0 / 5.0, 1.0 / 3.0];
    let s2 = 2.0 * s;
    let lm = A::fma(s2, z * horner::<A, 11>(z, &C), s2);
    A::fma(e, LN2_HI, lm + e * LN2_LO)
}

/// x^a for x > 0 (x ≥ 1e-300) and moderate a: e^(a ln x).
#[inline(always)]
pub fn pow<A: Arith>(x: f64, a: f64) -> f64 {
    exp::<A>(a * ln::<A>(x))
}

/// π in three parts: k·PI_A and k·PI_B are exact for |k| < 2²⁶.
const PI_A: f64 = 3.141_592_651_605_606;
const PI_B: f64 = 1.984_187_147_918_703_4e-9;
const PI_C: f64 = 1.144_237_745_221_966_4e-17;
const FRAC_1_PI: f64 = std::f64::consts::FRAC_1_PI;

/// cos θ for |θ| < 2²⁶·π/2 (≈ 10⁸ rad): [`sincos`]'s cosine (both series
/// run, the quadrant picks one; it serves only the continuous gust sums of
/// studies and tests, so one code for both is worth the few extra FMAs).
#[inline(always)]
pub fn cos<A: Arith>(theta: f64) -> f64 {
    sincos::<A>(theta).0
}

/// (cos θ, sin θ) for |θ| < 2²⁶·π/2 (≈ 10⁸ rad), from one reduction by π/2
/// (half the parts of π: still exact products) and two short series on
/// |r| ≤ π/4; the quadrant swaps and signs them.
#[inline(always)]
pub fn sincos<A: Arith>(theta: f64) -> (f64, f64) {
    let q = theta * (2.0 * FRAC_1_PI) + ROUND;
    let k = q - ROUND;
    let r = A::fma(-k, 0.5 * PI_C, A::fma(-k, 0.5 * PI_B, A::fma(-k, 0.5 * PI_A, theta))); // |r| ≤ π/4
    let z = r * r;
    // Taylor to r¹⁶ and r¹⁵: truncation < 3e-18 and < 5e-17 on |r| ≤ π/4.
    const C: [f64; 9] = [
        1.0 / 20_922_789_888_000.0,
        -1.0 / 87_178_291_200.0,
        1.0 / 479_001_600.0,
        -1.0 / 3_628_800.0,
        1.0 / 40_320.0,
        -1.0 / 720.0,
        1.0 / 24.0,
        -0.5,
        1.0,
    ];
    const S: [f64; 8] = [
        -1.0 / 1_307_674_368_000.0,
        1.0 / 6_227_020_800.0,
        -1.0 / 39_916_800.0,
        1.0 / 362_880.0,
        -1.0 / 5_040.0,
        1.0 / 120.0,
        -1.0 / 6.0,
        1.0,
    ];
    let c = horner::<A, 9>(z, &C);
    let s = r * horner::<A, 8>(z, &S);
    // Quadrant k mod 4 from the low bits of q: odd swaps the two; cos is
    // negated in quadrants 1 and 2, sin in 2 and 3.
    let bits = q.to_bits();
    let (c, s) = if bits & 1 == 1 { (s, c) } else { (c, s) };
    let (neg_c, neg_s) = (((bits ^ (bits >> 1)) & 1) << 63, ((bits >> 1) & 1) << 63);
    (f64::from_bits(c.to_bits() ^ neg_c), f64::from_bits(s.to_bits() ^ neg_s))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `in_chunks!` visits every index once, in order; `map_chunks!` covers
    /// every index, in chunks of 8 only from a length of 8 on, none past the
    /// end, and overlaps only off a multiple of 8.
    #[test]
    fn chunks_cover_every_index() {
        for len in 0..40 {
            let mut seen = Vec::new();
            in_chunks!(len, |j, W| seen.extend(j..j + W));
            assert_eq!(seen, (0..len).collect::<Vec<_>>(), "in_chunks, length {len}");
            let mut hits = vec![0; len];
            map_chunks!(len, |j, W| {
                assert!(len < 8 || W == 8, "length {len}: a chunk of {W}");
                hits[j..j + W].iter_mut().for_each(|h| *h += 1);
            });
            assert!(hits.iter().all(|&h| h == 1 || h == 2), "map_chunks, length {len}: {hits:?}");
            assert!(len % 8 != 0 || hits.iter().all(|&h| h == 1), "map_chunks, length {len}: overlaps at a multiple of 8");
        }
    }

    fn ulps(a: f64, b: f64) -> f64 {
        (a - b).abs() / (f64::EPSILON * b.abs().max(f64::MIN_POSITIVE))
    }

    /// Deterministic points spread over [lo, hi].
    fn points(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
        (0..=n).map(move |i| lo + (hi - lo) * (i as f64 / n as f64).powf(1.3))
    }

    #[test]
    fn atan2_matches_libm() {
        let mut worst: f64 = 0.0;
        for a in points(0.0, FRAC_PI_2, 20_000) {
            for r in [1.0, 0.37, 2.9] {
                let (s, c) = (r * a.sin(), r * a.cos());
                let want = s.atan2(c);
                worst = worst.max((atan2_first_quadrant::<Plain>(s, c) - want).abs());
                worst = worst.max((atan2_first_quadrant::<Fused>(s, c) - want).abs());
            }
        }
        assert!(worst < 4.0 * f64::EPSILON, "atan2 off by {worst:e} rad");
        assert_eq!(atan2_first_quadrant::<Plain>(0.0, 1.0), 0.0);
        assert!((atan2_first_quadrant::<Plain>(1.0, 0.0) - FRAC_PI_2).abs() < 1e-16);
    }

    #[test]
    fn exp_ln_pow_match_libm() {
        let mut worst: f64 = 0.0;
        for y in points(-50.0, 50.0, 50_000) {
            worst = worst.max(ulps(exp::<Plain>(y), y.exp())).max(ulps(exp::<Fused>(y), y.exp()));
        }
        assert!(worst < 3.0, "exp off by {worst} ulp");
        let mut worst: f64 = 0.0;
        for x in points(1e-12, 1e3, 50_000) {
            let want = x.ln();
            let err = |v: f64| (v - want).abs() / f64::EPSILON / want.abs().max(1.0);
            worst = worst.max(err(ln::<Plain>(x))).max(err(ln::<Fused>(x)));
        }
        assert!(worst < 3.0, "ln off by {worst} ulp");
        let mut worst: f64 = 0.0;
        for x in points(1e-6, 1.0, 50_000) {
            for a in [0.19, 0.11, 0.3, 1.0 / 7.0] {
                worst = worst.max(ulps(pow::<Plain>(x, a), x.powf(a))).max(ulps(pow::<Fused>(x, a), x.powf(a)));
            }
        }
        assert!(worst < 4.0, "pow off by {worst} ulp");
    }

    #[test]
    fn sincos_matches_libm_in_every_quadrant() {
        let mut worst: f64 = 0.0;
        // Far out and near the quadrant edges (odd multiples of π/4) alike.
        let edges = (-2000..2000).flat_map(|j| [-1e-12, 0.0, 1e-12].map(|d| (2 * j + 1) as f64 * std::f64::consts::FRAC_PI_4 + d));
        for t in points(-3.0e4, 3.0e4, 200_000).chain(edges) {
            for (c, s) in [sincos::<Plain>(t), sincos::<Fused>(t)] {
                worst = worst.max((c - t.cos()).abs()).max((s - t.sin()).abs());
            }
        }
        assert!(worst < 4.0 * f64::EPSILON, "sincos off by {worst:e}");
    }

    #[test]
    fn cos_matches_libm() {
        let mut worst: f64 = 0.0;
        for t in points(-3.0e4, 3.0e4, 200_000) {
            let want = t.cos();
            worst = worst.max((cos::<Plain>(t) - want).abs()).max((cos::<Fused>(t) - want).abs());
        }
        // Absolute: cos of a rounded argument is only as good as the argument's ulp allows.
        assert!(worst < 4.0 * f64::EPSILON, "cos off by {worst:e}");
    }
}
