//! Sparse storage for assembly: a node-block pattern that element matrices are scattered into
//! directly, and the congruence `Tᵀ A T` that applies the constraint reduction.
//!
//! The sparsity pattern of a finite-element matrix follows the node graph: DOF `(i, r)` couples
//! to `(j, c)` only when nodes `i` and `j` share an element (or a spring). The pattern is built
//! once from the element connectivity (6 × 6 dense blocks per connected node pair, rows sorted),
//! element matrices are added in place at positions found by a binary search in each node's
//! short neighbour list, and exact zeros — the membrane–bending decoupling of a flat shell, the
//! diagonal translational mass — are dropped when the CSC matrix is formed. This is the classic
//! direct-stiffness assembly into a precomputed profile (Hughes, *The Finite Element Method*,
//! §1.14; Saad, *Iterative Methods for Sparse Linear Systems*, §3.2). It replaces a triplet list
//! whose sort dominated assembly time; the result does not depend on the thread count because
//! elements are added in element order.
//!
//! The congruence is Gustavson's row-by-column product with a dense accumulator, applied to both
//! factors in one pass: column `j` of `Tᵀ A T` is `Σ_p T_pj Tᵀ A_{:,p}`. When the constraints
//! are supports alone, `T` only selects DOFs and the product is the submatrix of `A` on them,
//! copied directly (the same numbers: every entry is a one-term sum `1 · a · 1`).

use rayon::prelude::*;
use sprs::CsMat;

use crate::element::DOFS_PER_NODE;

const B: usize = DOFS_PER_NODE;

/// Most nodes an element added with [`NodeBlockMatrix::add_element`] may have (the 4-node
/// shell; beams have 2).
pub const MAX_ELEMENT_NODES: usize = 4;

/// A square matrix on `6 × nodes` DOFs with a fixed node-block sparsity pattern.
#[derive(Debug, Clone)]
pub struct NodeBlockMatrix {
    /// Neighbours of node `j` (itself included, ascending): `adjacent[start[j]..start[j + 1]]`.
    start: Vec<usize>,
    adjacent: Vec<usize>,
    /// Column-major values: DOF column `(j, c)` holds the 6 rows of each neighbour in turn.
    values: Vec<f64>,
}

impl NodeBlockMatrix {
    /// Empty (all-zero) matrix whose pattern couples every pair of nodes within each group
    /// (an element's or a spring's nodes); every node couples to itself. `Err((needed,
    /// available))` in bytes, before the values are allocated, when `copies` matrices of this
    /// pattern would not fit in the memory the system has left ([`crate::memory`]).
    pub fn new<'a>(
        nodes: usize,
        groups: impl IntoIterator<Item = &'a [usize]>,
        copies: u64,
    ) -> Result<Self, (u64, u64)> {
        let mut lists: Vec<Vec<usize>> = (0..nodes).map(|j| vec![j]).collect();
        for group in groups {
            for &j in group {
                lists[j].extend_from_slice(group);
            }
        }
        let mut start = Vec::with_capacity(nodes + 1);
        let mut adjacent = Vec::new();
        start.push(0);
        for mut list in lists {
            list.sort_unstable();
            list.dedup();
            adjacent.extend_from_slice(&list);
            start.push(adjacent.len());
        }
        let bytes = (adjacent.len() * B * B * std::mem::size_of::<f64>()) as u64;
        crate::memory::check(
            bytes.saturating_mul(copies),
            crate::memory::available_bytes(),
        )?;
        let values = vec![0.0; adjacent.len() * B * B];
        Ok(Self {
            start,
            adjacent,
            values,
        })
    }

    /// Same pattern, all values zero.
    pub fn zeros_like(&self) -> Self {
        Self {
            start: self.start.clone(),
            adjacent: self.adjacent.clone(),
            values: vec![0.0; self.values.len()],
        }
    }

    fn neighbours(&self, j: usize) -> &[usize] {
        &self.adjacent[self.start[j]..self.start[j + 1]]
    }

    /// Offset of DOF column `(j, c)` in `values`.
    fn column_offset(&self, j: usize, c: usize) -> usize {
        B * B * self.start[j] + B * (self.start[j + 1] - self.start[j]) * c
    }

    /// Adds the column-major `6k × 6k` matrix `a` acting on `nodes` (k ≤
    /// [`MAX_ELEMENT_NODES`] of them).
    ///
    /// Panics if two of the nodes are not coupled in the pattern: a programming error, since
    /// the pattern is built from the same connectivity.
    pub fn add_element(&mut self, nodes: &[usize], a: &[f64]) {
        let n = B * nodes.len();
        assert!(
            nodes.len() <= MAX_ELEMENT_NODES,
            "element of {} nodes",
            nodes.len()
        );
        debug_assert_eq!(a.len(), n * n);
        // Called once per element and matrix: the slots live on the stack.
        let mut slots = [0usize; MAX_ELEMENT_NODES];
        for (b, &nb) in nodes.iter().enumerate() {
            for (slot, na) in slots.iter_mut().zip(nodes) {
                *slot = self
                    .neighbours(nb)
                    .binary_search(na)
                    .expect("element nodes are coupled in the pattern");
            }
            for c in 0..B {
                let base = self.column_offset(nb, c);
                let column = &a[(B * b + c) * n..(B * b + c + 1) * n];
                for (a_node, &slot) in slots[..nodes.len()].iter().enumerate() {
                    let dst = &mut self.values[base + B * slot..base + B * slot + B];
                    for (d, s) in dst.iter_mut().zip(&column[B * a_node..B * a_node + B]) {
                        *d += s;
                    }
                }
            }
        }
    }

    /// Adds `v` at DOF `(row, column)`; both nodes must be coupled in the pattern.
    pub fn add(&mut self, row: usize, column: usize, v: f64) {
        let (ni, r) = (row / B, row % B);
        let (nj, c) = (column / B, column % B);
        let slot = self
            .neighbours(nj)
            .binary_search(&ni)
            .expect("nodes are coupled in the pattern");
        let base = self.column_offset(nj, c);
        self.values[base + B * slot + r] += v;
    }

    /// CSC matrix with sorted row indices, exact zeros dropped. The nonzeros are counted
    /// first, so the index and value arrays are allocated once at their final size (no
    /// reallocation copies, no slack).
    pub fn into_csc(self) -> CsMat<f64> {
        let nodes = self.start.len() - 1;
        let n = B * nodes;
        let nnz = self.values.iter().filter(|&&v| v != 0.0).count();
        let mut indptr = Vec::with_capacity(n + 1);
        let mut indices = Vec::with_capacity(nnz);
        let mut data = Vec::with_capacity(nnz);
        indptr.push(0);
        for j in 0..nodes {
            let neighbours = self.neighbours(j);
            for c in 0..B {
                let base = self.column_offset(j, c);
                for (slot, &ni) in neighbours.iter().enumerate() {
                    for r in 0..B {
                        let v = self.values[base + B * slot + r];
                        if v != 0.0 {
                            indices.push(B * ni + r);
                            data.push(v);
                        }
                    }
                }
                indptr.push(indices.len());
            }
        }
        CsMat::new_csc((n, n), indptr, indices, data)
    }
}

/// `Some(rows)` when `t` only selects DOFs: every column holds a single coefficient 1 and no
/// two columns share a row (supports alone, no joints or links); `rows[j]` is the full DOF of
/// reduced DOF `j`.
fn selected_rows(t: &CsMat<f64>) -> Option<Vec<usize>> {
    let mut rows = Vec::with_capacity(t.cols());
    let mut taken = vec![false; t.rows()];
    for col in t.outer_iterator() {
        let (&[row], &[coefficient]) = (col.indices(), col.data()) else {
            return None;
        };
        if coefficient != 1.0 || std::mem::replace(&mut taken[row], true) {
            return None;
        }
        rows.push(row);
    }
    Some(rows)
}

/// `Tᵀ A T` for a selection `T` ([`selected_rows`]): the submatrix of `A` on the selected
/// DOFs. The same numbers as the general product (each entry is `1 · a · 1`, one term), with
/// no accumulator pass.
fn select_submatrix(a: &CsMat<f64>, rows: &[usize]) -> CsMat<f64> {
    let m = rows.len();
    let mut reduced = vec![usize::MAX; a.rows()];
    for (q, &row) in rows.iter().enumerate() {
        reduced[row] = q;
    }
    let ascending = rows.windows(2).all(|w| w[0] < w[1]);
    let nnz: usize = rows
        .iter()
        .map(|&p| {
            let col = a.outer_view(p).expect("column in range");
            col.indices()
                .iter()
                .zip(col.data())
                .filter(|&(&i, &v)| reduced[i] != usize::MAX && v != 0.0)
                .count()
        })
        .sum();
    let mut indptr = Vec::with_capacity(m + 1);
    let mut indices = Vec::with_capacity(nnz);
    let mut data = Vec::with_capacity(nnz);
    indptr.push(0);
    let mut column: Vec<(usize, f64)> = Vec::new();
    for &p in rows {
        let col = a.outer_view(p).expect("column in range");
        column.clear();
        column.extend(
            col.indices()
                .iter()
                .zip(col.data())
                .filter(|&(&i, &v)| reduced[i] != usize::MAX && v != 0.0)
                .map(|(&i, &v)| (reduced[i], v)),
        );
        if !ascending || !col.indices().windows(2).all(|w| w[0] < w[1]) {
            column.sort_unstable_by_key(|&(q, _)| q);
        }
        for &(q, v) in &column {
            indices.push(q);
            data.push(v);
        }
        indptr.push(indices.len());
    }
    CsMat::new_csc((m, m), indptr, indices, data)
}

/// `Tᵀ A T` for a square CSC `A` (`n × n`) and a CSC `T` (`n × m`), as CSC with sorted
/// indices. Columns are formed in parallel; the result does not depend on the thread count
/// (each column is summed in the same order whatever thread forms it). Exact zeros are
/// dropped.
pub fn congruence(a: &CsMat<f64>, t: &CsMat<f64>) -> CsMat<f64> {
    assert!(a.is_csc() && t.is_csc(), "congruence takes CSC matrices");
    let n = t.rows();
    assert_eq!(a.shape(), (n, n), "A and T do not conform");
    match selected_rows(t) {
        Some(rows) => select_submatrix(a, &rows),
        None => gustavson_congruence(a, t),
    }
}

/// [`congruence`] for any `T`: Gustavson's product with a dense accumulator.
fn gustavson_congruence(a: &CsMat<f64>, t: &CsMat<f64>) -> CsMat<f64> {
    let m = t.cols();
    let t_rows: CsMat<f64> = t.to_csr();
    // A few chunks per thread: each holds an m-long accumulator, so their number must not
    // grow with m.
    let chunk_len = m
        .div_ceil(4 * rayon::current_num_threads())
        .max(512)
        .min(m.max(1));
    let chunks: Vec<(Vec<usize>, Vec<usize>, Vec<f64>)> = (0..m.div_ceil(chunk_len))
        .into_par_iter()
        .map(|chunk| {
            let columns = chunk * chunk_len..((chunk + 1) * chunk_len).min(m);
            let mut work = vec![0.0; m];
            let mut touched = vec![false; m];
            let mut rows: Vec<usize> = Vec::new();
            let mut counts = Vec::with_capacity(columns.len());
            let (mut indices, mut data) = (Vec::new(), Vec::new());
            for j in columns {
                let t_col = t.outer_view(j).expect("column in range");
                for (p, &tpj) in t_col.iter() {
                    let a_col = a.outer_view(p).expect("column in range");
                    for (i, &aip) in a_col.iter() {
                        let t_row = t_rows.outer_view(i).expect("row in range");
                        for (q, &tiq) in t_row.iter() {
                            if !touched[q] {
                                touched[q] = true;
                                rows.push(q);
                            }
                            work[q] += tiq * aip * tpj;
                        }
                    }
                }
                rows.sort_unstable();
                let before = indices.len();
                for &q in &rows {
                    let v = std::mem::replace(&mut work[q], 0.0);
                    touched[q] = false;
                    if v != 0.0 {
                        indices.push(q);
                        data.push(v);
                    }
                }
                counts.push(indices.len() - before);
                rows.clear();
            }
            (counts, indices, data)
        })
        .collect();
    let mut indptr = Vec::with_capacity(m + 1);
    indptr.push(0);
    let (mut indices, mut data) = (Vec::new(), Vec::new());
    for (counts, i, d) in chunks {
        for c in counts {
            indptr.push(indptr.last().copied().unwrap_or(0) + c);
        }
        indices.extend(i);
        data.extend(d);
    }
    CsMat::new_csc((m, m), indptr, indices, data)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sprs::TriMat;

    /// Dense copy, for comparing against straightforward triplet assembly.
    fn dense(a: &CsMat<f64>) -> Vec<Vec<f64>> {
        let mut d = vec![vec![0.0; a.cols()]; a.rows()];
        for (v, (i, j)) in a.iter() {
            d[i][j] += v;
        }
        d
    }

    #[test]
    fn scatter_matches_triplets_and_drops_zeros() {
        // Three overlapping "elements" on 4 nodes, with deterministic pseudo-random entries
        // and structural zeros; the reference is sprs' triplet summation.
        let groups: Vec<Vec<usize>> = vec![vec![0, 2], vec![2, 3, 1], vec![3, 0]];
        let mut block =
            NodeBlockMatrix::new(4, groups.iter().map(|g| g.as_slice()), 1).expect("fits");
        let mut tri = TriMat::new((24, 24));
        let mut seed = 7u64;
        for g in &groups {
            let n = 6 * g.len();
            let mut a = vec![0.0; n * n];
            for (k, v) in a.iter_mut().enumerate() {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                if k % 3 != 0 {
                    *v = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                }
            }
            block.add_element(g, &a);
            for (bj, &nj) in g.iter().enumerate() {
                for (ai, &ni) in g.iter().enumerate() {
                    for c in 0..6 {
                        for r in 0..6 {
                            let v = a[(6 * bj + c) * n + 6 * ai + r];
                            if v != 0.0 {
                                tri.add_triplet(6 * ni + r, 6 * nj + c, v);
                            }
                        }
                    }
                }
            }
        }
        block.add(5, 5, 2.5);
        tri.add_triplet(5, 5, 2.5);
        let ours = block.into_csc();
        let reference: CsMat<f64> = tri.to_csc();
        assert_eq!(dense(&ours), dense(&reference));
        assert!(ours.data().iter().all(|&v| v != 0.0));
        // Nodes 1 and 0 share no group, so their block is absent from the pattern.
        assert!(ours.get(0, 6).is_none());
    }

    #[test]
    fn a_selection_gives_the_general_products_numbers() {
        // Supports alone make T a selection: the submatrix must be the Gustavson product's
        // result bit for bit (the same one-term sums), zeros dropped alike.
        let mut at = TriMat::new((6, 6));
        let mut seed = 11u64;
        for j in 0..6 {
            for i in 0..6 {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                if (i + 2 * j) % 3 != 1 {
                    at.add_triplet(i, j, (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
                }
            }
        }
        let a: CsMat<f64> = at.to_csc();
        let mut tt = TriMat::new((6, 4));
        for (q, row) in [0, 2, 3, 5].into_iter().enumerate() {
            tt.add_triplet(row, q, 1.0);
        }
        let t: CsMat<f64> = tt.to_csc();
        assert!(selected_rows(&t).is_some());
        let fast = congruence(&a, &t);
        let general = gustavson_congruence(&a, &t);
        assert_eq!(fast.indptr().raw_storage(), general.indptr().raw_storage());
        assert_eq!(fast.indices(), general.indices());
        assert_eq!(fast.data(), general.data());
        // A tie (two rows in one column) or a scaled column is not a selection.
        let mut tie = TriMat::new((6, 1));
        tie.add_triplet(0, 0, 1.0);
        tie.add_triplet(1, 0, 2.0);
        assert!(selected_rows(&tie.to_csc()).is_none());
        let mut scaled = TriMat::new((6, 1));
        scaled.add_triplet(0, 0, 2.0);
        assert!(selected_rows(&scaled.to_csc()).is_none());
    }

    #[test]
    fn congruence_matches_sprs_products() {
        // A = tridiagonal 5 × 5, T eliminates DOF 4 (fixed) and ties DOF 1 = 2·DOF 0.
        let mut at = TriMat::new((5, 5));
        for i in 0..5 {
            at.add_triplet(i, i, 4.0 + i as f64);
            if i + 1 < 5 {
                at.add_triplet(i, i + 1, -1.0 - 0.1 * i as f64);
                at.add_triplet(i + 1, i, -1.0 - 0.1 * i as f64);
            }
        }
        let a: CsMat<f64> = at.to_csc();
        let mut tt = TriMat::new((5, 3));
        tt.add_triplet(0, 0, 1.0);
        tt.add_triplet(1, 0, 2.0);
        tt.add_triplet(2, 1, 1.0);
        tt.add_triplet(3, 2, 1.0);
        let t: CsMat<f64> = tt.to_csc();
        let ttr: CsMat<f64> = t.transpose_view().to_csc();
        let reference: CsMat<f64> = (&(&ttr * &a) * &t).to_csc();
        let ours = congruence(&a, &t);
        let (d1, d2) = (dense(&ours), dense(&reference));
        for (r1, r2) in d1.iter().zip(&d2) {
            for (x, y) in r1.iter().zip(r2) {
                assert!((x - y).abs() <= 1e-15 * y.abs().max(1.0), "{x} vs {y}");
            }
        }
    }
}
