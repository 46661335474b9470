//! The sparsity pattern of the P1–P1 system, computed once, and where each element's entries
//! go in it.
//!
//! Unknowns are interleaved per node: (u_x, u_y, u_z, p). The momentum equations of the
//! Laplacian-form Navier–Stokes do not couple velocity components, so a column of velocity
//! component c holds, for each neighbour i, rows (i, c) and (i, p): two entries; a pressure
//! column holds all four rows of each neighbour. Neighbours are sorted, so rows are sorted.

use faer::sparse::SymbolicSparseColMat;

pub fn dof(node: usize, component: usize) -> usize {
    4 * node + component
}

pub struct Pattern {
    pub symbolic: SymbolicSparseColMat<usize>,
    /// Sorted neighbours of each node (itself included), flattened with offsets.
    neighbour_start: Vec<usize>,
    neighbours: Vec<usize>,
}

impl Pattern {
    /// The pattern of a mesh whose elements (tetrahedra) couple all their nodes.
    pub fn new(nodes: usize, tets: &[[usize; 4]]) -> Pattern {
        let mut lists: Vec<Vec<usize>> = vec![Vec::new(); nodes];
        for t in tets {
            for &a in t {
                lists[a].extend_from_slice(t);
            }
        }
        let mut neighbour_start = Vec::with_capacity(nodes + 1);
        let mut neighbours = Vec::new();
        neighbour_start.push(0);
        for l in &mut lists {
            l.sort_unstable();
            l.dedup();
            neighbours.extend_from_slice(l);
            neighbour_start.push(neighbours.len());
        }
        let mut col_ptr = Vec::with_capacity(4 * nodes + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for j in 0..nodes {
            let nb = &neighbours[neighbour_start[j]..neighbour_start[j + 1]];
            for c in 0..4 {
                for &i in nb {
                    if c < 3 {
                        row_idx.push(dof(i, c));
                        row_idx.push(dof(i, 3));
                    } else {
                        row_idx.extend((0..4).map(|r| dof(i, r)));
                    }
                }
                col_ptr.push(row_idx.len());
            }
        }
        let symbolic = SymbolicSparseColMat::new_checked(4 * nodes, 4 * nodes, col_ptr, None, row_idx);
        Pattern { symbolic, neighbour_start, neighbours }
    }

    pub fn nnz(&self) -> usize {
        self.symbolic.row_idx().len()
    }

    /// Position of node i among the neighbours of node j.
    pub fn rank(&self, j: usize, i: usize) -> usize {
        let nb = &self.neighbours[self.neighbour_start[j]..self.neighbour_start[j + 1]];
        nb.binary_search(&i).expect("nodes of one element are neighbours")
    }

    pub fn degree(&self, j: usize) -> usize {
        self.neighbour_start[j + 1] - self.neighbour_start[j]
    }

    /// The neighbours of node j, in order.
    pub fn neighbours(&self, j: usize) -> &[usize] {
        &self.neighbours[self.neighbour_start[j]..self.neighbour_start[j + 1]]
    }

    /// Slot of row (i, ci) in column (j, cj), where i has rank k among j's neighbours.
    #[inline]
    pub fn slot(&self, j: usize, cj: usize, k: usize, ci: usize) -> usize {
        let start = self.symbolic.col_ptr()[dof(j, cj)];
        if cj < 3 {
            start + 2 * k + usize::from(ci == 3)
        } else {
            start + 4 * k + ci
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slots_address_the_rows_they_name() {
        let tets = [[0, 1, 2, 3], [1, 2, 3, 4]];
        let p = Pattern::new(5, &tets);
        let rows = p.symbolic.row_idx();
        for t in &tets {
            for &j in t {
                for &i in t {
                    let k = p.rank(j, i);
                    for cj in 0..4 {
                        let cis: Vec<usize> = if cj < 3 { vec![cj, 3] } else { vec![0, 1, 2, 3] };
                        for ci in cis {
                            assert_eq!(rows[p.slot(j, cj, k, ci)], dof(i, ci));
                        }
                    }
                }
            }
        }
        // Node 0 and node 4 share no element.
        assert!(p.neighbours(0).binary_search(&4).is_err());
        assert_eq!(p.nnz(), (5 * 5 - 2) * (3 * 2 + 4));
    }
}
