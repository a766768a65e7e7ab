//! The gusts in time. The frozen field is sampled at every node on a grid of
//! times, each sample holding the gust, its time rate and its gradients along
//! the wind and up, all at the node's position when its piece began (as
//! predicted, when the piece is made a little ahead of its start). Between
//! samples the gust at that reference position is the cubic Hermite
//! interpolant in time (C¹: no jump for a step to straddle, and far closer to
//! the continuous field than a held sample, which lags by half an interval),
//! and the node's displacement from the reference enters through the
//! gradients, interpolated linearly. Nothing is extrapolated but by a hair
//! (the tolerance on times) past a piece's end.
//!
//! Long waves change slowly, so their bands are sampled on coarser grids
//! (4, 16 and 64 times the finest, see
//! [`BandGroup`](super::turbulence::BandGroup)). The grids nest, and each
//! group keeps the sum of itself and of every coarser group over its own
//! piece, so the right-hand side evaluates one small polynomial per node and
//! component, and a coarse group costs only when its piece ends. Pure data
//! and arithmetic: the system supplies the samples.

#[cfg(target_arch = "x86_64")]
use crate::fastmath::Fused;
use crate::fastmath::map_chunks;
use crate::fastmath::{Arith, Plain, Simd};
use serde::{Deserialize, Serialize};

/// Samples of every node, structure of arrays: quantity `3·kind + c` of
/// node `i` at `(3·kind + c)·n + i`, for the components c = u, v, w of the
/// gust over the local mean speed and the kinds g, ∂g/∂t (at a fixed
/// position, 1/s), ∂g/∂ξ and ∂g/∂h (1/m), ξ the coordinate along the wind
/// and h the height. [`SAMPLE`] values per node.
pub const SAMPLE: usize = 12;
/// Coefficients per node of a piece, per component, in the piece's own time
/// σ ∈ [0, 1]: the gust at the reference position as a cubic (k = 0..4), and
/// the gradients along the wind (4..6) and up (6..8) as straight lines.
/// Coefficient `k` of component `c` of node `i` sits at `(3k + c)·n + i`, so
/// that each coefficient of all components is one run of 3n values.
pub const PIECE: usize = 24;

/// One band group's current piece.
#[derive(Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupPiece {
    /// Start of the piece [s].
    pub start_s: f64,
    /// End of the piece [s].
    pub end_s: f64,
    /// Reference position of every free node, where it was (or, renewed
    /// ahead, was predicted to be) at the start:
    /// all ξ, then all h [m].
    pub reference: Vec<f64>,
    /// Samples at the end of the piece, at the references (see [`SAMPLE`]).
    pub end: Vec<f64>,
    /// This group plus every coarser one over this piece (see [`PIECE`]):
    /// laid out so that every step below is a plain map over the nodes.
    pub sum: Vec<f64>,
}

impl GroupPiece {
    fn nodes(&self) -> usize {
        self.reference.len() / 2
    }
}

impl Clone for GroupPiece {
    fn clone(&self) -> Self {
        let Self { start_s, end_s, reference, end, sum } = self;
        Self { start_s: *start_s, end_s: *end_s, reference: reference.clone(), end: end.clone(), sum: sum.clone() }
    }
    /// In place, without allocating when the sizes agree (the destructuring
    /// makes a new field a compile error here, not a field left behind).
    fn clone_from(&mut self, src: &Self) {
        let Self { start_s, end_s, reference, end, sum } = src;
        (self.start_s, self.end_s) = (*start_s, *end_s);
        self.reference.clone_from(reference);
        self.end.clone_from(end);
        self.sum.clone_from(sum);
    }
}

/// Work space of a renewal: the starting samples (see [`SAMPLE`]) and the
/// references' shifts (6 per node).
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    /// Samples at the start of the piece being made.
    pub start: Vec<f64>,
    shift: Vec<f64>,
}

impl Scratch {
    /// Space for `nodes` nodes.
    pub fn new(nodes: usize) -> Self {
        Self { start: vec![0.0; SAMPLE * nodes], shift: vec![0.0; 6 * nodes] }
    }
}

/// The pieces of every band group, coarsest first; none while there are no
/// gusts (before the onset, or after the wind was changed: the next advance
/// starts afresh from the state).
///
/// Steps may straddle the ends of the finest pieces (the forcing is C¹
/// there): the pieces are renewed at the start of the step that would pass
/// the finest piece's end, from the nodes predicted to that end, so the
/// finest group's previous piece is kept for the evaluations before that end.
#[derive(Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GustPieces {
    /// Per band group, coarsest first.
    pub groups: Vec<GroupPiece>,
    /// The finest group's piece before its current one (which starts where
    /// it ends), from the last renewal ahead of a step; none after a fresh start.
    pub previous: Option<GroupPiece>,
}

impl Clone for GustPieces {
    fn clone(&self) -> Self {
        let Self { groups, previous } = self;
        Self { groups: groups.clone(), previous: previous.clone() }
    }
    fn clone_from(&mut self, src: &Self) {
        let Self { groups, previous } = src;
        self.groups.clone_from(groups);
        self.previous.clone_from(previous);
    }
}

/// Run `k` of `len` values of `v`.
#[inline(always)]
fn run(v: &[f64], k: usize, len: usize) -> &[f64] {
    &v[k * len..][..len]
}

#[inline(always)]
fn run_mut(v: &mut [f64], k: usize, len: usize) -> &mut [f64] {
    &mut v[k * len..][..len]
}

/// Writes into `sum` the pieces on σ ∈ [0, 1] between samples `a` and `b`,
/// `len_s` apart, for `n3` = 3 × nodes values per run: Hermite cubics for the
/// gusts, straight lines for the gradients.
#[inline(always)]
fn hermite(a: &[f64], b: &[f64], len_s: f64, n3: usize, sum: &mut [f64]) {
    let (ga, gb, da, db) = (run(a, 0, n3), run(b, 0, n3), run(a, 1, n3), run(b, 1, n3));
    run_mut(sum, 0, n3).copy_from_slice(ga);
    for (o, d) in run_mut(sum, 1, n3).iter_mut().zip(da) {
        *o = len_s * d;
    }
    for ((((o, ga), gb), da), db) in run_mut(sum, 2, n3).iter_mut().zip(ga).zip(gb).zip(da).zip(db) {
        *o = 3.0 * (gb - ga) - len_s * (2.0 * da + db);
    }
    for ((((o, ga), gb), da), db) in run_mut(sum, 3, n3).iter_mut().zip(ga).zip(gb).zip(da).zip(db) {
        *o = 2.0 * (ga - gb) + len_s * (da + db);
    }
    for (kind, k) in [(2, 4), (3, 6)] {
        let (xa, xb) = (run(a, kind, n3), run(b, kind, n3));
        run_mut(sum, k, n3).copy_from_slice(xa);
        for ((o, xa), xb) in run_mut(sum, k + 1, n3).iter_mut().zip(xa).zip(xb) {
            *o = xb - xa;
        }
    }
}

/// Adds to `sum` the pieces `p` at σ = α + βτ, as pieces in τ, carried to
/// references farther on by `d` (dξ, then dh, each repeated for the three
/// components): first order, the gradients carry the gust there.
#[inline(always)]
fn add_rescaled(p: &[f64], alpha: f64, beta: f64, d: &[f64], n3: usize, sum: &mut [f64]) {
    let k = |k: usize| run(p, k, n3);
    let (p0, p1, p2, p3) = (k(0), k(1), k(2), k(3));
    for ((((o, p0), p1), p2), p3) in run_mut(sum, 0, n3).iter_mut().zip(p0).zip(p1).zip(p2).zip(p3) {
        *o += p0 + alpha * (p1 + alpha * (p2 + alpha * p3));
    }
    for (((o, p1), p2), p3) in run_mut(sum, 1, n3).iter_mut().zip(p1).zip(p2).zip(p3) {
        *o += beta * (p1 + alpha * (2.0 * p2 + 3.0 * alpha * p3));
    }
    for ((o, p2), p3) in run_mut(sum, 2, n3).iter_mut().zip(p2).zip(p3) {
        *o += beta * beta * (p2 + 3.0 * alpha * p3);
    }
    for (o, p3) in run_mut(sum, 3, n3).iter_mut().zip(p3) {
        *o += beta * beta * beta * p3;
    }
    for (k0, dd) in [(4, run(d, 0, n3)), (6, run(d, 1, n3))] {
        let (g0, g1) = (k(k0), k(k0 + 1));
        // The gradient at the new time, and the gust it adds at the new reference.
        for (((o, g0), g1), dd) in run_mut(sum, 0, n3).iter_mut().zip(g0).zip(g1).zip(dd) {
            *o += dd * (g0 + alpha * g1);
        }
        for ((o, g1), dd) in run_mut(sum, 1, n3).iter_mut().zip(g1).zip(dd) {
            *o += dd * beta * g1;
        }
        for ((o, g0), g1) in run_mut(sum, k0, n3).iter_mut().zip(g0).zip(g1) {
            *o += g0 + alpha * g1;
        }
        for (o, g1) in run_mut(sum, k0 + 1, n3).iter_mut().zip(g1) {
            *o += beta * g1;
        }
    }
}

/// `d` = (new − old) references, dξ then dh, each repeated for the three
/// components (6 per node).
#[inline(always)]
fn shifts(new: &[f64], old: &[f64], n: usize, d: &mut [f64]) {
    for (q, (new, old)) in [(&new[..n], &old[..n]), (&new[n..2 * n], &old[n..2 * n])].into_iter().enumerate() {
        for c in 0..3 {
            for ((d, a), b) in d[(3 * q + c) * n..][..n].iter_mut().zip(new).zip(old) {
                *d = a - b;
            }
        }
    }
}

/// The pieces' evaluation at σ = `s` (see [`GustPieces::eval`]) into
/// `out` (u, v, w). Its own function with every slice a parameter of its
/// own, so that the compiler knows they do not overlap and vectorises the
/// loops; one build per instruction-set level. The displacements from the
/// references are formed in the loop (no scratch), and every component's
/// run of nodes goes in whole vectors (`map_chunks!`).
#[inline(always)]
fn eval_kernel<A: Arith>(s: f64, sum: &[f64], reference: &[f64], [xi, h]: [&[f64]; 2], out: [&mut [f64]; 3]) {
    let n = xi.len();
    let n3 = 3 * n;
    let p = [xi, &h[..n], &reference[..n], &reference[n..2 * n]];
    let k = [run(sum, 0, n3), run(sum, 1, n3), run(sum, 2, n3), run(sum, 3, n3), run(sum, 4, n3), run(sum, 5, n3), run(sum, 6, n3), run(sum, 7, n3)];
    let [u, v, w] = out;
    let (u, v, w) = (&mut u[..n], &mut v[..n], &mut w[..n]);
    map_chunks!(n, |i, W| eval_chunk::<A, W>(s, i, n, k, p, u, v, w));
}

/// Nodes `i..i + W` of [`eval_kernel`], all three components: the
/// coefficient runs `k` (component c of node i at `c·n + i`), position and
/// reference `p` (ξ, h, ξ_ref, h_ref); the displacements are formed once.
/// (No closures: they would not take the caller's target features.)
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn eval_chunk<A: Arith, const W: usize>(s: f64, i: usize, n: usize, k: [&[f64]; 8], p: [&[f64]; 4], u: &mut [f64], v: &mut [f64], w: &mut [f64]) {
    let [xi, h, xi_ref, h_ref] = p;
    let (xi, h, xi_ref, h_ref) = (&xi[i..i + W], &h[i..i + W], &xi_ref[i..i + W], &h_ref[i..i + W]);
    let mut dxi = [0.0; W];
    let mut dh = [0.0; W];
    for j in 0..W {
        dxi[j] = xi[j] - xi_ref[j];
        dh[j] = h[j] - h_ref[j];
    }
    eval_component::<A, W>(s, i, k, &dxi, &dh, &mut u[i..i + W]);
    eval_component::<A, W>(s, n + i, k, &dxi, &dh, &mut v[i..i + W]);
    eval_component::<A, W>(s, 2 * n + i, k, &dxi, &dh, &mut w[i..i + W]);
}

/// One component of [`eval_chunk`]: its coefficients from `at` in every run.
#[inline(always)]
fn eval_component<A: Arith, const W: usize>(s: f64, at: usize, k: [&[f64]; 8], dxi: &[f64; W], dh: &[f64; W], out: &mut [f64]) {
    let [c0, c1, c2, c3, x0, x1, h0, h1] = k;
    let (c0, c1, c2, c3) = (&c0[at..at + W], &c1[at..at + W], &c2[at..at + W], &c3[at..at + W]);
    let (x0, x1, h0, h1) = (&x0[at..at + W], &x1[at..at + W], &h0[at..at + W], &h1[at..at + W]);
    let out = &mut out[..W];
    for j in 0..W {
        let at_reference = A::fma(A::fma(A::fma(c3[j], s, c2[j]), s, c1[j]), s, c0[j]);
        out[j] = A::fma(A::fma(h1[j], s, h0[j]), dh[j], A::fma(A::fma(x1[j], s, x0[j]), dxi[j], at_reference));
    }
}

macro_rules! eval_build {
    ($(#[$attr:meta])* $name:ident, $arith:ty) => {
        $(#[$attr])*
        #[inline(never)]
        fn $name(s: f64, sum: &[f64], reference: &[f64], position: [&[f64]; 2], out: [&mut [f64]; 3]) {
            eval_kernel::<$arith>(s, sum, reference, position, out);
        }
    };
}

eval_build!(eval_baseline, Plain);
#[cfg(target_arch = "x86_64")]
eval_build!(#[target_feature(enable = "avx2,fma")] eval_avx2_fma, Fused);
#[cfg(target_arch = "x86_64")]
eval_build!(#[target_feature(enable = "avx512f,avx2,fma")] eval_avx512, Fused);

impl GustPieces {
    /// Whether pieces are in place.
    pub fn is_active(&self) -> bool {
        !self.groups.is_empty()
    }

    /// Drops the pieces: the next renewal starts afresh.
    pub fn clear(&mut self) {
        self.groups.clear();
        self.previous = None;
    }

    /// End of the finest piece [s]: how far the forcing reaches before it
    /// needs renewing (infinite when there are no pieces).
    pub fn next_event_s(&self) -> f64 {
        self.groups.last().map_or(f64::INFINITY, |p| p.end_s)
    }

    /// End of the finest group's previous piece [s] (−∞ when none): a
    /// renewal before it would drop a piece a step still needs.
    pub fn previous_end_s(&self) -> f64 {
        self.previous.as_ref().map_or(f64::NEG_INFINITY, |p| p.end_s)
    }

    /// The finest piece in force at time `t`: the previous one up to its end.
    fn piece_at(&self, t: f64) -> Option<&GroupPiece> {
        match &self.previous {
            Some(p) if t <= p.end_s => Some(p),
            _ => self.groups.last(),
        }
    }

    /// Keeps the finest piece as the previous one, before a renewal ahead
    /// of its end, which must renew the finest group: its sum is swapped
    /// out, not copied, since that renewal writes it anew (`join`); no
    /// allocation after the first.
    pub fn keep_previous(&mut self) {
        let Some(f) = self.groups.last_mut() else { return };
        match &mut self.previous {
            Some(p) => {
                let GroupPiece { start_s, end_s, reference, end, sum } = p;
                (*start_s, *end_s) = (f.start_s, f.end_s);
                reference.clone_from(&f.reference);
                end.clone_from(&f.end);
                std::mem::swap(sum, &mut f.sum);
            }
            None => self.previous = Some(f.clone()),
        }
    }

    /// Gets ready to renew at time `t` for `groups` band groups and `nodes`
    /// nodes: returns the coarsest group to renew (every finer one follows:
    /// the grids nest), `groups` when none is due; all of them when there are
    /// no pieces yet.
    pub fn first_due(&mut self, t: f64, eps: f64, groups: usize, nodes: usize) -> usize {
        if self.groups.len() != groups {
            self.clear();
            self.groups.resize_with(groups, || GroupPiece {
                reference: vec![0.0; 2 * nodes],
                end: vec![0.0; SAMPLE * nodes],
                sum: vec![0.0; PIECE * nodes],
                ..GroupPiece::default()
            });
            return 0;
        }
        self.groups.iter().position(|p| t >= p.end_s - eps).unwrap_or(groups)
    }

    /// Starts group `g`'s next piece at `t` from nodes at `reference` (all ξ,
    /// then all h), `interval_s` long but ending no later than the next
    /// coarser group's piece (so the pieces nest whatever the intervals);
    /// returns the end [s]. If the piece continues the last one (it ended at `t`),
    /// `scratch.start` receives the last end samples carried to the new
    /// references and `true` is returned; otherwise the caller samples the
    /// start itself. Then write the end samples into `groups[g].end` and call
    /// [`join`](Self::join).
    #[inline(always)]
    pub fn open(&mut self, g: usize, t: f64, interval_s: f64, eps: f64, reference: &[f64], scratch: &mut Scratch) -> (f64, bool) {
        let Scratch { start, shift } = scratch;
        let p = &mut self.groups[g];
        let (n, n3) = (p.nodes(), 3 * p.nodes());
        let continues = p.end_s > p.start_s && t >= p.end_s - eps;
        if continues {
            shifts(reference, &p.reference, n, shift);
            start[..SAMPLE * n].copy_from_slice(&p.end);
            for (kind, q) in [(2, 0), (3, 1)] {
                let (grad, dd) = (run(&p.end, kind, n3), run(shift, q, n3));
                for ((g, grad), dd) in run_mut(start, 0, n3).iter_mut().zip(grad).zip(dd) {
                    *g += dd * grad;
                }
            }
        }
        let coarser_end = if g > 0 { self.groups[g - 1].end_s } else { f64::INFINITY };
        let p = &mut self.groups[g];
        p.reference.copy_from_slice(&reference[..2 * n]);
        p.start_s = t;
        p.end_s = (t + interval_s).min(coarser_end);
        (p.end_s, continues)
    }

    /// Completes group `g`'s open piece from the samples `start` at its start
    /// and its end samples: the Hermite piece plus the next coarser group's
    /// sum, rescaled to this piece and carried to its references.
    #[inline(always)]
    pub fn join(&mut self, g: usize, scratch: &mut Scratch) {
        let Scratch { start, shift } = scratch;
        let (coarser, rest) = self.groups.split_at_mut(g);
        let piece = &mut rest[0];
        let n = piece.nodes();
        let (t, len) = (piece.start_s, piece.end_s - piece.start_s);
        hermite(start, &piece.end, len, 3 * n, &mut piece.sum);
        if let Some(o) = coarser.last() {
            let span = o.end_s - o.start_s;
            shifts(&piece.reference, &o.reference, n, shift);
            add_rescaled(&o.sum, (t - o.start_s) / span, len / span, shift, 3 * n, &mut piece.sum);
        }
    }

    /// Gust over U at time `t` of every node at `position` (ξ along the
    /// wind and height h of each [m]) into `out` (u, v, w of each; zero
    /// without pieces), in the arithmetic of `simd` (lowered to what the CPU
    /// runs).
    pub fn eval(&self, simd: Simd, t: f64, position: [&[f64]; 2], out: [&mut [f64]; 3]) {
        let n = position[0].len();
        let Some(p) = self.piece_at(t) else {
            out.into_iter().for_each(|o| o[..n].fill(0.0));
            return;
        };
        let s = (t - p.start_s) / (p.end_s - p.start_s);
        let (r, sum) = (&p.reference[..2 * n], &p.sum[..PIECE * n]);
        match simd.usable() {
            // SAFETY: `usable` keeps only levels the CPU supports.
            #[cfg(target_arch = "x86_64")]
            Simd::Avx512 => unsafe { eval_avx512(s, sum, r, position, out) },
            // SAFETY: as above.
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2Fma => unsafe { eval_avx2_fma(s, sum, r, position, out) },
            _ => eval_baseline(s, sum, r, position, out),
        }
    }

    /// Gust over U of node `i` alone at time `t`, position (`xi`, `h`).
    pub fn at_node(&self, i: usize, t: f64, xi: f64, h: f64) -> [f64; 3] {
        let Some(p) = self.piece_at(t) else { return [0.0; 3] };
        let n = p.nodes();
        let s = (t - p.start_s) / (p.end_s - p.start_s);
        let (dx, dh) = (xi - p.reference[i], h - p.reference[n + i]);
        std::array::from_fn(|c| {
            let k = |k: usize| p.sum[(3 * k + c) * n + i];
            let at_reference = ((k(3) * s + k(2)) * s + k(1)) * s + k(0);
            at_reference + (k(4) + k(5) * s) * dx + (k(6) + k(7) * s) * dh
        })
    }

    /// Checks a restored set of pieces for time `t`: none, or one per group
    /// with `nodes` finite entries, each inside the next coarser one (what
    /// the renewals rely on), the finest one reaching from `t` or from the
    /// end of its previous piece, which then must hold `t`.
    pub fn check(&self, groups: usize, nodes: usize, t: f64) -> Result<(), String> {
        if self.groups.is_empty() {
            return if self.previous.is_none() { Ok(()) } else { Err("the state's gust pieces are incomplete".into()) };
        }
        let eps = 1e-9 * t.abs().max(1.0);
        let fits = |p: &GroupPiece| {
            p.end.len() == SAMPLE * nodes
                && p.sum.len() == PIECE * nodes
                && p.reference.len() == 2 * nodes
                && p.reference.iter().chain(&p.sum).chain(&p.end).all(|v| v.is_finite())
                && p.start_s.is_finite()
                && p.end_s.is_finite()
                && p.end_s > p.start_s
        };
        if self.groups.len() != groups || !self.groups.iter().chain(&self.previous).all(fits) {
            return Err("the state's gust pieces do not fit this model".into());
        }
        let finest = &self.groups[groups - 1];
        let from = match &self.previous {
            Some(p) if (p.end_s - finest.start_s).abs() <= eps => p.start_s,
            Some(_) => f64::NAN, // a previous piece that does not join the finest one
            None => finest.start_s,
        };
        let timed = from - eps <= t
            && t <= finest.end_s + eps
            && self.groups.windows(2).all(|w| w[1].start_s >= w[0].start_s - eps && w[1].end_s <= w[0].end_s + eps);
        if timed { Ok(()) } else { Err(format!("the state's gust pieces do not cover its time t = {t} s, or do not nest")) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wind::turbulence::BandGroup;

    /// A frozen two-wave field g = cos(k₁(ξ − Ut)) + cos(k₂(ξ − Ut)) + 0.01 h,
    /// one wave per group, seen by a node moving along ξ and h: the sample
    /// of group `g` for one node (u only).
    fn field(g: usize, xi: f64, h: f64, t: f64) -> [f64; SAMPLE] {
        let (k, u) = (if g == 0 { 0.05 } else { 4.0 }, 10.0);
        let th = k * (xi - u * t);
        let w = if g == 0 { 0.01 } else { 0.0 };
        let mut s = [0.0; SAMPLE];
        (s[0], s[3], s[6], s[9]) = (th.cos() + w * h, k * u * th.sin(), -k * th.sin(), w);
        s
    }

    fn path(t: f64) -> [f64; 2] {
        [0.5 * (1.3 * t).sin(), 300.0 + 0.4 * (0.7 * t).cos()]
    }

    /// The renewal as the system does it, at the node's position now.
    fn renew(pieces: &mut GustPieces, t: f64, dt: f64, groups: &[BandGroup]) {
        renew_from(pieces, t, &path(t), dt, groups);
    }

    /// The renewal of the pieces ending at `t` from the node at `r` (where
    /// it was when the step that crosses `t` began), keeping the previous one.
    fn renew_from(pieces: &mut GustPieces, t: f64, r: &[f64; 2], dt: f64, groups: &[BandGroup]) {
        let eps = 1e-12;
        let mut scratch = Scratch::new(1);
        if pieces.is_active() {
            pieces.keep_previous();
        }
        for (g, group) in groups.iter().enumerate().skip(pieces.first_due(t, eps, groups.len(), 1)) {
            let (end, continues) = pieces.open(g, t, dt * group.multiple as f64, eps, r, &mut scratch);
            if !continues {
                scratch.start.copy_from_slice(&field(g, r[0], r[1], t));
            }
            pieces.groups[g].end.copy_from_slice(&field(g, r[0], r[1], end));
            pieces.join(g, &mut scratch);
        }
    }

    /// What the pieces of `pieces_follow_a_two_rate_field_along_a_moving_node`
    /// may be off by, with references taken `lead` before the pieces start.
    fn error_bound(dt: f64, lead: f64) -> f64 {
        // Hermite in time for the fast wave (ω = 40 rad/s), plus k²δξ²/2 with
        // δξ ≤ 0.65 m/s · (lead + 0.02 s) (fast) and ≤ 0.65 · 0.32 s (slow), plus the
        // gradient's straight line in time, off by (ωΔ)²/8 of k, times δξ;
        // and what carrying the last end to the new reference leaves out at
        // second order: k²δξ in the gradient and k²Uδξ in the rate (times
        // Δ·4/27, the largest Hermite weight of a rate), and k²δξ²/2 again.
        let (k, fast, slow) = (4.0, 0.65 * (lead + dt), 0.65 * (lead + 16.0 * dt));
        (40.0 * dt).powi(4) / 384.0
            + (0.5 * 16.0 * dt).powi(4) / 384.0
            + (k * fast).powi(2)
            + 0.5 * (0.05 * slow).powi(2)
            + (40.0 * dt).powi(2) / 8.0 * k * fast
            + k * k * fast * fast
            + k * k * 10.0 * fast * dt * 4.0 / 27.0
    }

    /// Renewed at the start of a step that crosses the finest piece's end
    /// (from where the node was then), the pieces serve the evaluations
    /// before that end from the previous piece, bit for bit as before the
    /// renewal, are continuous across it, and follow the field after it to
    /// the bound of the longer displacement.
    #[test]
    fn a_renewal_ahead_of_the_end_keeps_the_previous_piece_until_then() {
        let groups = [BandGroup { chunks: 0..1, multiple: 16 }, BandGroup { chunks: 1..2, multiple: 1 }];
        let (dt, lead) = (0.02, 0.007);
        let mut pieces = GustPieces::default();
        renew(&mut pieces, 0.013, dt, &groups);
        let at = |pieces: &GustPieces, t: f64| {
            let mut out = [0.0; 3];
            let p = path(t);
            pieces.eval(Simd::Baseline, t, [&p[..1], &p[1..]], out.each_mut().map(std::slice::from_mut));
            out[0]
        };
        let (mut worst, mut jump) = (0.0f64, 0.0f64);
        for _ in 0..150 {
            let end = pieces.next_event_s();
            let start = end - lead;
            let probes: Vec<f64> = (0..=4).map(|k| start + lead * k as f64 / 4.0).collect();
            let before: Vec<u64> = probes.iter().map(|&t| at(&pieces, t).to_bits()).collect();
            renew_from(&mut pieces, end, &path(start), dt, &groups);
            assert_eq!(probes.iter().map(|&t| at(&pieces, t).to_bits()).collect::<Vec<_>>(), before, "before {end}");
            assert_eq!(pieces.previous_end_s(), end);
            // The rate is below 40 rad/s · 1.01: over 1e-9 s a continuous value moves < 5e-8.
            jump = jump.max((at(&pieces, end + 1e-9) - at(&pieces, end)).abs());
            let next = pieces.next_event_s();
            for k in 1..=10 {
                let tk = end + (next - end) * k as f64 / 10.0;
                let p = path(tk);
                worst = worst.max((at(&pieces, tk) - (field(0, p[0], p[1], tk)[0] + field(1, p[0], p[1], tk)[0])).abs());
            }
        }
        let bound = error_bound(dt, lead);
        assert!(worst < bound, "worst {worst:e} against {bound:e}");
        assert!(worst > 1e-3 * bound, "suspiciously exact: {worst:e}");
        assert!(jump < 5e-8, "a jump of {jump:e} at a piece boundary");
        assert!(pieces.check(2, 1, pieces.next_event_s() - 0.5 * dt - lead).is_ok());
    }

    /// The pieces follow the field along the moving node to the Hermite
    /// error (ωΔ)⁴/384 plus the second-order displacement terms, stay
    /// continuous across the ends of pieces, and nest.
    #[test]
    fn pieces_follow_a_two_rate_field_along_a_moving_node() {
        let groups = [BandGroup { chunks: 0..1, multiple: 16 }, BandGroup { chunks: 1..2, multiple: 1 }];
        let dt = 0.02;
        let mut pieces = GustPieces::default();
        let (mut t, mut worst, mut jump) = (0.013, 0.0f64, 0.0f64);
        let mut out = [0.0; 3];
        let mut before: Option<f64> = None;
        let at = |pieces: &GustPieces, t: f64, out: &mut [f64; 3]| {
            let p = path(t);
            pieces.eval(Simd::Baseline, t, [&p[..1], &p[1..]], out.each_mut().map(std::slice::from_mut));
            out[0]
        };
        while t < 4.0 {
            renew(&mut pieces, t, dt, &groups);
            if let Some(b) = before {
                jump = jump.max((at(&pieces, t, &mut out) - b).abs());
            }
            let end = pieces.next_event_s();
            for k in 0..=10 {
                let tk = t + (end - t) * k as f64 / 10.0;
                let p = path(tk);
                let want = field(0, p[0], p[1], tk)[0] + field(1, p[0], p[1], tk)[0];
                worst = worst.max((at(&pieces, tk, &mut out) - want).abs());
            }
            before = Some(at(&pieces, end, &mut out));
            t = end;
        }
        let bound = error_bound(dt, 0.0);
        assert!(worst < bound, "worst {worst:e} against {bound:e}");
        assert!(worst > 1e-3 * bound, "suspiciously exact: {worst:e}");
        assert!(jump < 1e-12, "a jump of {jump:e} at a piece boundary");
        // One node alone, as `Simulator::gust_over_u` reads it, agrees with the batch.
        let (tq, p) = (t - 0.004, path(t - 0.004));
        assert!((pieces.at_node(0, tq, p[0], p[1])[0] - at(&pieces, tq, &mut out)).abs() < 1e-15);
        let (coarse, fine) = (&pieces.groups[0], &pieces.groups[1]);
        assert!((coarse.end_s - coarse.start_s - 16.0 * dt).abs() < 1e-12, "{coarse:?}");
        assert!(fine.end_s <= coarse.end_s && fine.start_s >= coarse.start_s, "the pieces do not nest");
    }

    #[test]
    fn rescale_is_a_change_of_variable() {
        // One node: coefficient k of component c at 3k + c.
        let p = [0.3, -1.2, 0.7, 2.1, 0.5, 0.25, -1.0, 2.0];
        let mut all = [0.0; PIECE];
        for (k, v) in p.iter().enumerate() {
            all[3 * k] = *v;
        }
        all[2] = 1.0;
        let d = [0.1, 0.1, 0.1, -0.2, -0.2, -0.2];
        let mut q = [0.0; PIECE];
        add_rescaled(&all, 0.25, 0.5, &d, 3, &mut q);
        let comp = |v: &[f64; PIECE], c: usize| -> [f64; 8] { std::array::from_fn(|k| v[3 * k + c]) };
        let at = |c: [f64; 8], s: f64, d: [f64; 2]| c[0] + s * (c[1] + s * (c[2] + s * c[3])) + (c[4] + s * c[5]) * d[0] + (c[6] + s * c[7]) * d[1];
        for s in [0.0, 0.3, 1.0] {
            // The same gust at the same place and time, from either reference.
            let (here, there) = ([0.05, 0.07], [0.05 + d[0], 0.07 + d[3]]);
            assert!((at(comp(&q, 0), s, here) - at(p, 0.25 + 0.5 * s, there)).abs() < 1e-15);
        }
        assert_eq!(comp(&q, 2), [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    }
}
