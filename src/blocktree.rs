//! Symmetric positive definite linear systems with 3×3 blocks whose block
//! graph is a forest (the cables of the antenna meet at the payload but form
//! no loop): eliminated leaves first, there is no fill-in, so factoring and
//! solving cost O(nodes). Pure linear algebra; it knows no physics.

/// A 3×3 matrix, row-major.
pub type M3 = [f64; 9];

/// An SPD block matrix on a forest of nodes, and its factorisation.
#[derive(Debug, Clone)]
pub struct BlockTree {
    /// Non-root nodes, every child before its parent.
    order: Vec<usize>,
    /// One root per tree.
    roots: Vec<usize>,
    /// Parent of each node (`usize::MAX` for a root).
    parent: Vec<usize>,
    diag: Vec<M3>,
    /// Block between a node and its parent (symmetric matrices only).
    off: Vec<M3>,
    /// Inverse of each node's Schur-complemented diagonal block.
    inv: Vec<M3>,
}

fn mul(a: &M3, b: &M3) -> M3 {
    let mut c = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
        }
    }
    c
}

fn mul_vec(a: &M3, x: &[f64]) -> [f64; 3] {
    [a[0] * x[0] + a[1] * x[1] + a[2] * x[2], a[3] * x[0] + a[4] * x[1] + a[5] * x[2], a[6] * x[0] + a[7] * x[1] + a[8] * x[2]]
}

/// Inverse of a symmetric positive definite 3×3 matrix (None if it is not).
fn inverse_spd(a: &M3) -> Option<M3> {
    let c00 = a[4] * a[8] - a[5] * a[7];
    let c01 = a[5] * a[6] - a[3] * a[8];
    let c02 = a[3] * a[7] - a[4] * a[6];
    let det = a[0] * c00 + a[1] * c01 + a[2] * c02;
    if !(det > 0.0 && a[0] > 0.0 && det.is_finite()) {
        return None;
    }
    let r = 1.0 / det;
    let i01 = (a[2] * a[7] - a[1] * a[8]) * r;
    let i02 = (a[1] * a[5] - a[2] * a[4]) * r;
    let i12 = (a[2] * a[3] - a[0] * a[5]) * r;
    Some([c00 * r, i01, i02, c01 * r, (a[0] * a[8] - a[2] * a[6]) * r, i12, c02 * r, (a[1] * a[6] - a[0] * a[7]) * r, (a[0] * a[4] - a[1] * a[3]) * r])
}

impl BlockTree {
    /// The block pattern of `n` nodes joined by `edges`; None if the edges
    /// close a loop. Repeated edges are one block.
    pub fn new(n: usize, edges: impl IntoIterator<Item = (usize, usize)>) -> Option<Self> {
        let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (a, b) in edges {
            if a != b && !adj[a].contains(&b) {
                adj[a].push(b);
                adj[b].push(a);
            }
        }
        let mut degree: Vec<usize> = adj.iter().map(Vec::len).collect();
        let mut done = vec![false; n];
        let mut parent = vec![usize::MAX; n];
        let mut order = Vec::with_capacity(n);
        let mut leaves: Vec<usize> = (0..n).filter(|&i| degree[i] == 1).collect();
        while let Some(i) = leaves.pop() {
            if done[i] || degree[i] != 1 {
                continue;
            }
            let p = *adj[i].iter().find(|&&j| !done[j]).expect("a leaf has one live neighbour");
            done[i] = true;
            parent[i] = p;
            order.push(i);
            degree[i] = 0;
            degree[p] -= 1;
            if degree[p] == 1 {
                leaves.push(p);
            }
        }
        let mut roots = Vec::new();
        for i in 0..n {
            if !done[i] {
                if degree[i] != 0 {
                    return None; // part of a loop
                }
                roots.push(i);
            }
        }
        Some(Self { order, roots, parent, diag: vec![[0.0; 9]; n], off: vec![[0.0; 9]; n], inv: vec![[0.0; 9]; n] })
    }

    /// Zeroes every block before a new assembly.
    pub fn clear(&mut self) {
        self.diag.fill([0.0; 9]);
        self.off.fill([0.0; 9]);
    }

    /// Adds `m` to the diagonal block of node `i`.
    pub fn add_diag(&mut self, i: usize, m: &M3) {
        for (d, v) in self.diag[i].iter_mut().zip(m) {
            *d += v;
        }
    }

    /// Adds symmetric `m` to the block between neighbours `i` and `j`.
    pub fn add_edge(&mut self, i: usize, j: usize, m: &M3) {
        let child = if self.parent[i] == j { i } else { j };
        debug_assert!(self.parent[child] == if child == i { j } else { i }, "not an edge of the pattern");
        for (d, v) in self.off[child].iter_mut().zip(m) {
            *d += v;
        }
    }

    /// Factors the assembled matrix; false if it is not positive definite.
    pub fn factor(&mut self) -> bool {
        for k in 0..self.order.len() {
            let i = self.order[k];
            let Some(inv) = inverse_spd(&self.diag[i]) else { return false };
            self.inv[i] = inv;
            // Schur complement onto the parent: D_p −= B D_i⁻¹ B (B symmetric).
            let s = mul(&mul(&self.off[i], &inv), &self.off[i]);
            let p = self.parent[i];
            for (d, v) in self.diag[p].iter_mut().zip(&s) {
                *d -= v;
            }
        }
        for k in 0..self.roots.len() {
            let r = self.roots[k];
            let Some(inv) = inverse_spd(&self.diag[r]) else { return false };
            self.inv[r] = inv;
        }
        true
    }

    /// Solves A x = b in place (3 entries per node) with the last factorisation.
    pub fn solve(&self, b: &mut [f64]) {
        for &i in &self.order {
            let p = self.parent[i];
            let w = mul_vec(&self.off[i], &mul_vec(&self.inv[i], &b[3 * i..3 * i + 3]));
            for k in 0..3 {
                b[3 * p + k] -= w[k];
            }
        }
        for &r in &self.roots {
            let x = mul_vec(&self.inv[r], &b[3 * r..3 * r + 3]);
            b[3 * r..3 * r + 3].copy_from_slice(&x);
        }
        for &i in self.order.iter().rev() {
            let p = self.parent[i];
            let bp = mul_vec(&self.off[i], &b[3 * p..3 * p + 3]);
            let r = [b[3 * i] - bp[0], b[3 * i + 1] - bp[1], b[3 * i + 2] - bp[2]];
            let x = mul_vec(&self.inv[i], &r);
            b[3 * i..3 * i + 3].copy_from_slice(&x);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dense SPD matrix on a small tree (a star of two chains plus a
    /// detached pair), solved blockwise and checked by multiplying back.
    #[test]
    fn solves_a_tree_and_rejects_a_loop() {
        let edges = [(0, 1), (1, 2), (0, 3), (3, 4), (5, 6)];
        let mut t = BlockTree::new(7, edges).expect("a forest");
        let n = 7;
        let mut dense = vec![0.0; 9 * n * n];
        let blk = |s: f64| -> M3 { [s, 0.1 * s, 0.05, 0.1 * s, 1.3 * s, -0.2, 0.05, -0.2, 0.9 * s] };
        for i in 0..n {
            let m = blk(10.0 + i as f64);
            t.add_diag(i, &m);
            for r in 0..3 {
                for c in 0..3 {
                    dense[(3 * i + r) * 3 * n + 3 * i + c] += m[3 * r + c];
                }
            }
        }
        for &(a, b) in &edges {
            let m = blk(-1.5);
            t.add_edge(a, b, &m);
            for r in 0..3 {
                for c in 0..3 {
                    dense[(3 * a + r) * 3 * n + 3 * b + c] += m[3 * r + c];
                    dense[(3 * b + r) * 3 * n + 3 * a + c] += m[3 * r + c];
                }
            }
        }
        assert!(t.factor());
        let b: Vec<f64> = (0..3 * n).map(|k| (k as f64 * 0.7).sin()).collect();
        let mut x = b.clone();
        t.solve(&mut x);
        for r in 0..3 * n {
            let ax: f64 = (0..3 * n).map(|c| dense[r * 3 * n + c] * x[c]).sum();
            assert!((ax - b[r]).abs() < 1e-12, "row {r}: {ax} vs {}", b[r]);
        }
        assert!(BlockTree::new(3, [(0, 1), (1, 2), (2, 0)]).is_none());
    }
}
