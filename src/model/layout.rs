//! Where each quantity lives in the ODE state: the only index arithmetic on it.
//!
//! `y = [x | y | z | v_x | v_y | v_z | ∫(L_d − L) dt per winch | δ per winch | L_m per winch]`
//! (the winch offsets only with the winch limits on, the mesh lengths only
//! with remeshed tethers), each of the
//! first six a run over the free nodes (structure of arrays, as the
//! evaluation's own buffers are, so gathers are copies, not shuffles).

use nalgebra::Vector3;
use std::ops::Range;

/// The layout of a state of `free` nodes and `integrals` controller integrals.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateLayout {
    free: usize,
    integrals: usize,
    drives: usize,
    meshes: usize,
}

impl StateLayout {
    /// A state of `free` free nodes and `integrals` controller integrals.
    pub const fn new(free: usize, integrals: usize) -> Self {
        Self { free, integrals, drives: 0, meshes: 0 }
    }

    /// A state of `free` free nodes, `integrals` controller integrals and
    /// `drives` winch offsets (the winch limits' states, after the integrals).
    pub const fn with_drives(free: usize, integrals: usize, drives: usize) -> Self {
        Self { free, integrals, drives, meshes: 0 }
    }

    /// This layout with `meshes` mesh lengths after the offsets (remeshed tethers).
    pub const fn with_meshes(self, meshes: usize) -> Self {
        Self { meshes, ..self }
    }

    /// The remeshed tethers' mesh lengths L_m [m] (see [`crate::physics::cable::Cable::paid_at_first`]).
    #[inline]
    pub const fn mesh_run(&self) -> Range<usize> {
        let o = 6 * self.free + self.integrals + self.drives;
        o..o + self.meshes
    }

    /// Number of winch offset states.
    #[inline]
    pub const fn drives(&self) -> usize {
        self.drives
    }

    /// The winches' offsets from their length law [m].
    #[inline]
    pub const fn drive_run(&self) -> Range<usize> {
        let o = 6 * self.free + self.integrals;
        o..o + self.drives
    }

    /// Number of free nodes.
    #[inline]
    pub const fn free_nodes(&self) -> usize {
        self.free
    }

    /// Number of controller integrals.
    #[inline]
    pub const fn integrals(&self) -> usize {
        self.integrals
    }

    /// Length of the state vector.
    #[inline]
    pub const fn dim(&self) -> usize {
        6 * self.free + self.integrals + self.drives + self.meshes
    }

    /// Component `k` (0 = x, 1 = y, 2 = z) of every free node's position.
    #[inline]
    pub const fn position_run(&self, k: usize) -> Range<usize> {
        k * self.free..(k + 1) * self.free
    }

    /// Component `k` of every free node's velocity.
    #[inline]
    pub const fn velocity_run(&self, k: usize) -> Range<usize> {
        (3 + k) * self.free..(4 + k) * self.free
    }

    /// All positions (x, y, z runs).
    #[inline]
    pub const fn positions(&self) -> Range<usize> {
        0..3 * self.free
    }

    /// All velocities (v_x, v_y, v_z runs).
    #[inline]
    pub const fn velocities(&self) -> Range<usize> {
        3 * self.free..6 * self.free
    }

    /// The controller integrals.
    #[inline]
    pub const fn integral_run(&self) -> Range<usize> {
        6 * self.free..6 * self.free + self.integrals
    }

    /// Index of component `k` of free node `i`'s position.
    #[inline]
    pub const fn position_index(&self, i: usize, k: usize) -> usize {
        k * self.free + i
    }

    /// Index of component `k` of free node `i`'s velocity.
    #[inline]
    pub const fn velocity_index(&self, i: usize, k: usize) -> usize {
        (3 + k) * self.free + i
    }

    /// Position of free node `i` in `y` [m].
    #[inline]
    pub fn position(&self, y: &[f64], i: usize) -> Vector3<f64> {
        Vector3::new(y[i], y[self.free + i], y[2 * self.free + i])
    }

    /// Velocity of free node `i` in `y` [m/s].
    #[inline]
    pub fn velocity(&self, y: &[f64], i: usize) -> Vector3<f64> {
        let o = 3 * self.free;
        Vector3::new(y[o + i], y[o + self.free + i], y[o + 2 * self.free + i])
    }

    /// Writes the position of free node `i` into `y`.
    #[inline]
    pub fn set_position(&self, y: &mut [f64], i: usize, p: &Vector3<f64>) {
        for k in 0..3 {
            y[self.position_index(i, k)] = p[k];
        }
    }

    /// Writes the velocity of free node `i` into `y`.
    #[inline]
    pub fn set_velocity(&self, y: &mut [f64], i: usize, v: &Vector3<f64>) {
        for k in 0..3 {
            y[self.velocity_index(i, k)] = v[k];
        }
    }

    /// A zero state with free node `i` at `positions[i]`.
    pub fn state_at(&self, positions: &[Vector3<f64>]) -> Vec<f64> {
        let mut y = vec![0.0; self.dim()];
        for (i, p) in positions.iter().take(self.free).enumerate() {
            self.set_position(&mut y, i, p);
        }
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_tile_the_state_without_overlap() {
        let l = StateLayout::with_drives(5, 3, 3).with_meshes(3);
        let mut seen = vec![0; l.dim()];
        for k in 0..3 {
            l.position_run(k).chain(l.velocity_run(k)).for_each(|i| seen[i] += 1);
        }
        l.integral_run().chain(l.drive_run()).chain(l.mesh_run()).for_each(|i| seen[i] += 1);
        assert!(seen.iter().all(|&c| c == 1), "{seen:?}");
        let mut y = vec![0.0; l.dim()];
        l.set_position(&mut y, 4, &Vector3::new(1.0, 2.0, 3.0));
        l.set_velocity(&mut y, 0, &Vector3::new(-1.0, -2.0, -3.0));
        assert_eq!(l.position(&y, 4), Vector3::new(1.0, 2.0, 3.0));
        assert_eq!(l.velocity(&y, 0), Vector3::new(-1.0, -2.0, -3.0));
        assert_eq!((y[4], y[9], y[14], y[15], y[20], y[25]), (1.0, 2.0, 3.0, -1.0, -2.0, -3.0));
    }
}
