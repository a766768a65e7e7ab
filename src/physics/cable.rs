//! A cable (tether or leash) as a chain of straight lumped-mass elements
//! (paper eqs. 3, 7, 8, 9, 10, 12).
//!
//! Each element carries a linear elastic tension T = EA·ε (zero when slack),
//! internal damping C_v·l̇ on its rate of stretch, aerodynamic drag from the
//! loading functions f_p, f_q using the mean of its two end nodes' relative air
//! velocities, and its weight; half of the drag and the weight go to each end
//! node. The cable's total unstretched length is set from outside (the winch).
//! It is spread over the elements in fixed proportions (the paper's scheme:
//! a payout of tens of metres never drives one element to zero length), or,
//! for a remeshed tether ([`Cable::paid_at_first`]), taken up by the element
//! at the winch alone: the other elements are rope of constant length, and
//! rope reeled in leaves the model at the winch.

use crate::fastmath::{self, Arith};
use crate::params::Rope;
use crate::physics::loading;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Properties of one element, derived once from its rope.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ElementProps {
    /// Axial stiffness EA [N].
    pub ea_n: f64,
    /// Damping coefficient C_v [N·s/m] on the rate of stretch.
    pub damping_n_s_m: f64,
    /// Mass per unstretched length μ [kg/m].
    pub mass_per_length_kg_m: f64,
    /// ½ ρ C_d d_c [kg/m²]: drag per unit length per (m/s)².
    pub drag_factor_kg_m2: f64,
}

impl ElementProps {
    /// Element properties of `rope` in air of density `air_density` [kg/m³].
    pub fn from_rope(rope: &Rope, air_density: f64) -> Self {
        Self {
            ea_n: rope.axial_stiffness_n(),
            damping_n_s_m: rope.damping_n_s_m(),
            mass_per_length_kg_m: rope.mass_per_length_kg_m(),
            drag_factor_kg_m2: 0.5 * air_density * rope.drag_coefficient * rope.diameter_m,
        }
    }
}

/// Tension of an element [N]: EA·ε + C_v·l̇ when stretched, never compressive.
#[inline]
pub fn tension(props: &ElementProps, length_m: f64, unstretched_m: f64, stretch_rate_m_s: f64) -> f64 {
    if length_m <= unstretched_m {
        return 0.0;
    }
    let t = props.ea_n * (length_m - unstretched_m) / unstretched_m + props.damping_n_s_m * stretch_rate_m_s;
    t.max(0.0)
}

/// Aerodynamic drag on a whole element [N] (paper eq. 9): `axis` is the unit
/// tangent, `rel` the air's velocity relative to the element's centre. Normal
/// drag acts along the normal part of `rel`, tangential drag along its
/// tangential part.
#[inline]
pub fn drag(props: &ElementProps, unstretched_m: f64, axis: &Vector3<f64>, rel: &Vector3<f64>) -> Vector3<f64> {
    let speed2 = rel.norm_squared();
    if speed2 == 0.0 || props.drag_factor_kg_m2 == 0.0 {
        return Vector3::zeros();
    }
    let speed = speed2.sqrt();
    let along = rel.dot(axis);
    let normal = rel - axis * along;
    let normal_speed = normal.norm();
    let (cos_eta, sin_eta) = (along.abs() / speed, normal_speed / speed);
    let k = props.drag_factor_kg_m2 * unstretched_m * speed2;
    let mut d = Vector3::zeros();
    if normal_speed > 1e-12 * speed {
        d += normal * (k * loading::normal_from_cos_sin(cos_eta, sin_eta) / normal_speed);
    }
    let eta = sin_eta.atan2(cos_eta);
    d += axis * (k * loading::tangential(eta) * along.signum());
    d
}

/// One cable: its nodes (global indices), element properties and how its total
/// unstretched length is shared among the elements: element e holds
/// `share[e]·L + offset_m[e]` of a total L (at least `min_element_m`).
#[derive(Debug, Clone)]
pub struct Cable {
    /// Global node indices, from end A (`nodes[0]`) to end B; one more than elements.
    pub nodes: Vec<usize>,
    /// Per-element properties.
    pub props: Vec<ElementProps>,
    /// Share of the total unstretched length held by each element (sums to 1).
    pub share: Vec<f64>,
    /// Per element a length it holds beyond its share [m] (sums to 0);
    /// empty: none (fixed proportions).
    pub offset_m: Vec<f64>,
    /// Shortest unstretched length of an element with an offset [m] (a
    /// floor against a winch reeling faster than the remeshing follows).
    pub min_element_m: f64,
    /// Total unstretched length it is built with [m] (a winch-driven
    /// cable's current length is the forcing's, see `forcing::winch`).
    pub length_m: f64,
}

impl Cable {
    /// A uniform cable of `elements` equal elements of `props`, through `nodes`.
    pub fn uniform(nodes: Vec<usize>, props: ElementProps, length_m: f64) -> Self {
        let n = nodes.len() - 1;
        assert!(n >= 1, "a cable needs at least one element");
        Self { nodes, props: vec![props; n], share: vec![1.0 / n as f64; n], offset_m: Vec::new(), min_element_m: 0.0, length_m }
    }

    /// A cable through `nodes` whose first element (at `nodes[0]`, the
    /// winch) takes up every change of its mesh length L_m, the others being
    /// rope of `element_m` each; a total L other than L_m scales every
    /// element by L / L_m (the offsets' `ratio`). Built at the total length
    /// of as many elements of `element_m`, its first element at least
    /// `min_element_m`.
    pub fn paid_at_first(nodes: Vec<usize>, props: ElementProps, element_m: f64, min_element_m: f64) -> Self {
        let n = nodes.len() - 1;
        assert!(n >= 1, "a cable needs at least one element");
        let mut share = vec![0.0; n];
        share[0] = 1.0;
        let mut offset_m = vec![element_m; n];
        offset_m[0] = -((n - 1) as f64) * element_m;
        Self { nodes, props: vec![props; n], share, offset_m, min_element_m, length_m: n as f64 * element_m }
    }

    /// Number of elements.
    pub fn elements(&self) -> usize {
        self.props.len()
    }

    /// Unstretched length of element `e` when the cable is `length_m` long [m].
    #[inline]
    pub fn element_length_m(&self, e: usize, length_m: f64) -> f64 {
        self.element_length_scaled_m(e, length_m, 1.0)
    }

    /// Unstretched length of element `e` when the cable is `length_m` long
    /// with its offsets scaled by `ratio` (see [`Cable::paid_at_first`]) [m].
    #[inline]
    pub fn element_length_scaled_m(&self, e: usize, length_m: f64, ratio: f64) -> f64 {
        if self.offset_m.is_empty() { self.share[e] * length_m } else { (self.share[e] * length_m + self.offset_m[e] * ratio).max(self.min_element_m) }
    }

    /// Elastic energy ½ EA (l − l_u)² / l_u of the stretched elements at a
    /// total unstretched length `length_m`, offsets scaled by `ratio` [J].
    pub fn elastic_energy_j(&self, pos: &[Vector3<f64>], length_m: f64, ratio: f64) -> f64 {
        (0..self.elements())
            .map(|e| {
                let lu = self.element_length_scaled_m(e, length_m, ratio);
                let l = (pos[self.nodes[e + 1]] - pos[self.nodes[e]]).norm();
                if l > lu { 0.5 * self.props[e].ea_n * (l - lu).powi(2) / lu } else { 0.0 }
            })
            .sum()
    }
}

/// Per-element inputs and outputs of [`ElementBatch::forces_with`], as structure of
/// arrays so that the element loop is a pure map the compiler can vectorise.
/// The caller gathers node data into the inputs (element order is up to it)
/// and scatters the outputs back.
#[derive(Debug, Clone, Default)]
pub struct ElementBatch {
    /// Node B minus node A position, x, y, z [m].
    pub dx: [Vec<f64>; 3],
    /// Node B minus node A velocity [m/s].
    pub dv: [Vec<f64>; 3],
    /// Relative air velocity at the element centre (mean of its two nodes') [m/s].
    pub rel: [Vec<f64>; 3],
    /// Unstretched length [m].
    pub lu: Vec<f64>,
    /// Axial stiffness EA [N].
    pub ea: Vec<f64>,
    /// Damping coefficient C_v [N·s/m].
    pub cv: Vec<f64>,
    /// Drag factor ½ ρ C_d d_c [kg/m²].
    pub df: Vec<f64>,
    /// Output: tension [N].
    pub t: Vec<f64>,
    /// Output: force on node A (axis·T + half the drag) [N].
    pub fa: [Vec<f64>; 3],
    /// Output: force on node B (−axis·T + half the drag) [N].
    pub fb: [Vec<f64>; 3],
}

/// An element's unit axis (up for a zero length) and tension, EA (l − l_u)/l_u
/// + C_v l̇ while stretched and zero otherwise, from its end-node separation
/// `d` and relative velocity `dv`: one expression for the forces and for the
/// outputs' tensions, so the two agree bit for bit.
#[inline(always)]
fn axis_and_tension(d: [f64; 3], dv: [f64; 3], lu: f64, ea: f64, cv: f64) -> ([f64; 3], f64) {
    let l = ((d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]).sqrt();
    let inv_l = 1.0 / l;
    let axis = if l > 0.0 { [d[0] * inv_l, d[1] * inv_l, d[2] * inv_l] } else { [0.0, 0.0, 1.0] };
    let rate = (dv[0] * axis[0] + dv[1] * axis[1]) + dv[2] * axis[2];
    let stretched = ea * (l - lu) / lu + cv * rate;
    (axis, if l <= lu { 0.0 } else { stretched.max(0.0) })
}

impl ElementBatch {
    /// Room for `n` elements.
    pub fn new(n: usize) -> Self {
        let v = || vec![0.0; n];
        let v3 = || [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        Self { dx: v3(), dv: v3(), rel: v3(), lu: v(), ea: v(), cv: v(), df: v(), t: v(), fa: v3(), fb: v3() }
    }

    /// Number of elements it holds.
    pub fn len(&self) -> usize {
        self.lu.len()
    }

    /// True when it holds no element.
    pub fn is_empty(&self) -> bool {
        self.lu.is_empty()
    }


    /// The tensions alone into `t`, the same expressions as
    /// [`forces_with`](Self::forces_with) (bit for bit): for outputs, which
    /// need no drag.
    #[inline(always)]
    pub fn tensions(&mut self) {
        let n = self.len();
        let [dx, dy, dz] = &self.dx;
        let [dvx, dvy, dvz] = &self.dv;
        let (lu, ea, cv) = (&self.lu[..n], &self.ea[..n], &self.cv[..n]);
        let (dx, dy, dz, dvx, dvy, dvz) = (&dx[..n], &dy[..n], &dz[..n], &dvx[..n], &dvy[..n], &dvz[..n]);
        let out_t = &mut self.t[..n];
        for e in 0..n {
            out_t[e] = axis_and_tension([dx[e], dy[e], dz[e]], [dvx[e], dvy[e], dvz[e]], lu[e], ea[e], cv[e]).1;
        }
    }

    /// Tension and end forces of every element: the arithmetic of [`tension`]
    /// and [`drag`] on each, with a polynomial atan2 (a few ulp) and
    /// reciprocals of the length and the speed in place of three divisions
    /// each (a rounding's difference), with the rounding of `A`; inlined into
    /// its caller (so it takes the caller's target features).
    #[inline(always)]
    pub fn forces_with<A: Arith>(&mut self) {
        let n = self.len();
        let [dx, dy, dz] = &self.dx;
        let [dvx, dvy, dvz] = &self.dv;
        let [rx, ry, rz] = &self.rel;
        let (lu, ea, cv, df) = (&self.lu[..n], &self.ea[..n], &self.cv[..n], &self.df[..n]);
        let (dx, dy, dz, dvx, dvy, dvz, rx, ry, rz) = (&dx[..n], &dy[..n], &dz[..n], &dvx[..n], &dvy[..n], &dvz[..n], &rx[..n], &ry[..n], &rz[..n]);
        let out_t = &mut self.t[..n];
        let [fax, fay, faz] = &mut self.fa;
        let [fbx, fby, fbz] = &mut self.fb;
        let (fax, fay, faz, fbx, fby, fbz) = (&mut fax[..n], &mut fay[..n], &mut faz[..n], &mut fbx[..n], &mut fby[..n], &mut fbz[..n]);
        for e in 0..n {
            let ([ax, ay, az], t) = axis_and_tension([dx[e], dy[e], dz[e]], [dvx[e], dvy[e], dvz[e]], lu[e], ea[e], cv[e]);
            out_t[e] = t;
            // Drag (see `drag`), written without early returns.
            let (vx, vy, vz) = (rx[e], ry[e], rz[e]);
            let speed2 = (vx * vx + vy * vy) + vz * vz;
            let speed = speed2.sqrt();
            let along = (vx * ax + vy * ay) + vz * az;
            let (nx, ny, nz) = (vx - ax * along, vy - ay * along, vz - az * along);
            let normal_speed = ((nx * nx + ny * ny) + nz * nz).sqrt();
            let inv_speed = 1.0 / speed;
            let (cos_eta, sin_eta) = (along.abs() * inv_speed, normal_speed * inv_speed);
            let k = df[e] * lu[e] * speed2;
            let live = !(speed2 == 0.0 || df[e] == 0.0);
            let sn = if live && normal_speed > 1e-12 * speed { k * loading::normal_from_cos_sin_with::<A>(cos_eta, sin_eta) / normal_speed } else { 0.0 };
            let eta = fastmath::atan2_first_quadrant::<A>(sin_eta, cos_eta);
            let st = if live { k * loading::tangential_with::<A>(eta) * 1.0f64.copysign(along) } else { 0.0 };
            let (hx, hy, hz) = (0.5 * (nx * sn + ax * st), 0.5 * (ny * sn + ay * st), 0.5 * (nz * sn + az * st));
            let (tx, ty, tz) = (ax * t, ay * t, az * t);
            fax[e] = tx + hx;
            fay[e] = ty + hy;
            faz[e] = tz + hz;
            fbx[e] = -tx + hx;
            fby[e] = -ty + hy;
            fbz[e] = -tz + hz;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fastmath::{Fused, Plain};

    fn props() -> ElementProps {
        ElementProps::from_rope(&Rope::default(), 1.225)
    }

    #[test]
    fn slack_element_carries_no_tension() {
        assert_eq!(tension(&props(), 9.9, 10.0, 5.0), 0.0);
        let p = props();
        let t = tension(&p, 10.01, 10.0, 0.0);
        assert!((t - p.ea_n * 0.001).abs() < 1e-6 * t);
    }

    #[test]
    fn cross_flow_drag_is_full_normal_drag() {
        let p = props();
        let axis = Vector3::z();
        let rel = Vector3::new(10.0, 0.0, 0.0);
        let d = drag(&p, 100.0, &axis, &rel);
        // f_p(π/2) = 1: D = ½ ρ C_d d l |v|² along the flow; f_q(π/2) = 0 (clamped).
        let expect = 0.5 * 1.225 * 1.2 * 0.0185 * 100.0 * 100.0;
        assert!((d.x - expect).abs() < 1e-9 * expect);
        assert!(d.y.abs() < 1e-12);
        assert!(d.z.abs() < 1e-3 * expect);
    }

    #[test]
    fn axial_flow_drag_is_tangential_only() {
        let p = props();
        let axis = Vector3::z();
        let rel = Vector3::new(0.0, 0.0, -10.0);
        let d = drag(&p, 100.0, &axis, &rel);
        let expect = 0.5 * 1.225 * 1.2 * 0.0185 * 100.0 * 100.0 * 0.02008;
        assert!(d.x.abs() < 1e-12 && d.y.abs() < 1e-12);
        assert!((d.z + expect).abs() < 1e-9 * expect, "{d}");
    }

    /// The batch loop the right-hand side runs must compute what the scalar
    /// reference functions [`tension`] and [`drag`] define (review: only the
    /// scalar copy had hand-checked tests).
    #[test]
    fn batch_forces_match_the_scalar_reference_element_by_element() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut r = || {
            seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let p = props();
        let n = 64;
        let mut b = ElementBatch::new(n);
        let mut cases = Vec::new();
        for e in 0..n {
            let lu = 50.0 + 100.0 * r().abs();
            // Directions all round, stretched by up to ±1 % (some slack), flows up to 15 m/s.
            let axis = Vector3::new(r(), r(), r()).normalize();
            let l = lu * (1.0 + 0.01 * r());
            let dx = axis * l;
            let dv = Vector3::new(r(), r(), r()) * 0.5;
            let rel = if e % 16 == 0 { axis * 7.0 } else { Vector3::new(r(), r(), r()) * 15.0 };
            for k in 0..3 {
                (b.dx[k][e], b.dv[k][e], b.rel[k][e]) = (dx[k], dv[k], rel[k]);
            }
            (b.lu[e], b.ea[e], b.cv[e], b.df[e]) = (lu, p.ea_n, p.damping_n_s_m, p.drag_factor_kg_m2);
            cases.push((lu, l, axis, dv, rel));
        }
        for simd in [false, true] {
            // Fused outside an FMA build rounds as the FMA build does (slowly).
            if simd { b.forces_with::<Fused>() } else { b.forces_with::<Plain>() }
            for (e, (lu, l, axis, dv, rel)) in cases.iter().enumerate() {
                let t = tension(&p, *l, *lu, dv.dot(axis));
                let half = 0.5 * drag(&p, *lu, axis, rel);
                let fa = axis * t + half;
                let fb = -axis * t + half;
                let scale = t.abs().max(half.norm()).max(1.0);
                assert!((b.t[e] - t).abs() <= 1e-9 * scale, "element {e}: tension {} vs {t}", b.t[e]);
                for k in 0..3 {
                    assert!((b.fa[k][e] - fa[k]).abs() <= 1e-9 * scale, "element {e}, simd {simd}: fa {} vs {}", b.fa[k][e], fa[k]);
                    assert!((b.fb[k][e] - fb[k]).abs() <= 1e-9 * scale, "element {e}, simd {simd}: fb {} vs {}", b.fb[k][e], fb[k]);
                }
            }
        }
    }
}
