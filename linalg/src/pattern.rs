//! The sparsity pattern of a nodal finite-element operator, computed once from the elements:
//! node i couples with node j when an element holds both. Rows are sorted, so an entry's slot
//! is found by binary search (or precomputed by the caller's element slot maps).

use faer::sparse::{SparseColMatRef, SparseRowMatRef, SymbolicSparseColMat, SymbolicSparseRowMat};

pub struct Pattern {
    rows: SymbolicSparseRowMat<usize>,
    /// The same arrays read as columns: for a symmetric pattern, the transpose is itself, so a
    /// symmetric matrix's CSR values are also its CSC values (what faer's Cholesky reads).
    cols: SymbolicSparseColMat<usize>,
    blocks: Vec<usize>,
}

impl Pattern {
    /// The pattern of `nodes` nodes coupled by `elements` (each couples all its nodes).
    pub fn from_elements<const K: usize>(nodes: usize, elements: &[[usize; K]]) -> Pattern {
        // Count, then fill, then sort and deduplicate each row: O(nnz log degree), no
        // per-row allocation.
        let mut count = vec![0usize; nodes + 1];
        for e in elements {
            for &a in e {
                count[a + 1] += K;
            }
        }
        for i in 0..nodes {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut raw = vec![0usize; count[nodes]];
        for e in elements {
            for &a in e {
                raw[fill[a]..fill[a] + K].copy_from_slice(e);
                fill[a] += K;
            }
        }
        let mut row_ptr = Vec::with_capacity(nodes + 1);
        let mut col_idx = Vec::with_capacity(raw.len() / 2);
        row_ptr.push(0);
        for i in 0..nodes {
            let row = &mut raw[count[i]..count[i + 1]];
            row.sort_unstable();
            let start = col_idx.len();
            for &j in row.iter() {
                if col_idx.len() == start || *col_idx.last().unwrap() != j {
                    col_idx.push(j);
                }
            }
            if col_idx.len() == start || !col_idx[start..].contains(&i) {
                // An isolated node still gets its diagonal.
                let at = start + col_idx[start..].partition_point(|&j| j < i);
                col_idx.insert(at, i);
            }
            row_ptr.push(col_idx.len());
        }
        let rows = SymbolicSparseRowMat::new_checked(nodes, nodes, row_ptr.clone(), None, col_idx.clone());
        let cols = SymbolicSparseColMat::new_checked(nodes, nodes, row_ptr, None, col_idx);
        let blocks = crate::parallel::row_blocks(rows.row_ptr());
        Pattern { rows, cols, blocks }
    }

    /// Entry offsets of the rows (rows + 1 of them).
    pub fn row_ptr(&self) -> &[usize] {
        self.rows.row_ptr()
    }

    /// The rows' blocks (`parallel::row_blocks`).
    pub fn blocks(&self) -> &[usize] {
        &self.blocks
    }

    pub fn n(&self) -> usize {
        self.rows.nrows()
    }

    pub fn nnz(&self) -> usize {
        self.rows.col_idx().len()
    }

    /// Columns of row i, sorted.
    pub fn row(&self, i: usize) -> &[usize] {
        let p = self.rows.row_ptr();
        &self.rows.col_idx()[p[i]..p[i + 1]]
    }

    /// First slot of row i.
    pub fn row_start(&self, i: usize) -> usize {
        self.rows.row_ptr()[i]
    }

    /// Slot of entry (i, j); panics if the pattern does not hold it.
    pub fn slot(&self, i: usize, j: usize) -> usize {
        self.row_start(i) + self.row(i).binary_search(&j).expect("entry in the pattern")
    }

    pub fn diagonal_slot(&self, i: usize) -> usize {
        self.slot(i, i)
    }

    pub fn csr<'a>(&'a self, values: &'a [f64]) -> SparseRowMatRef<'a, usize, f64> {
        SparseRowMatRef::new(self.rows.as_ref(), values)
    }

    /// The matrix as CSC, valid only when `values` are symmetric.
    pub fn csc_of_symmetric<'a>(&'a self, values: &'a [f64]) -> SparseColMatRef<'a, usize, f64> {
        SparseColMatRef::new(self.cols.as_ref(), values)
    }

    pub(crate) fn symbolic_cols(&self) -> &SymbolicSparseColMat<usize> {
        &self.cols
    }

    /// y = A x, a thread per row block.
    pub fn multiply(&self, values: &[f64], x: &[f64], y: &mut [f64]) {
        let (p, c) = (self.rows.row_ptr(), self.rows.col_idx());
        crate::parallel::for_blocks(y, 1, &self.blocks, |_, rows, part| {
            for (i, yi) in rows.zip(part) {
                // As slices, so that only the gather from x is bounds-checked.
                let (a, j) = (&values[p[i]..p[i + 1]], &c[p[i]..p[i + 1]]);
                let mut s = 0.0;
                for (&a, &j) in a.iter().zip(j) {
                    s += a * x[j];
                }
                *yi = s;
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_tetrahedra_share_a_face() {
        let p = Pattern::from_elements(6, &[[0, 1, 2, 3], [1, 2, 3, 4]]);
        assert_eq!(p.row(0), &[0, 1, 2, 3]);
        assert_eq!(p.row(1), &[0, 1, 2, 3, 4]);
        assert_eq!(p.row(4), &[1, 2, 3, 4]);
        assert_eq!(p.row(5), &[5], "an isolated node keeps its diagonal");
        assert_eq!(p.nnz(), 4 + 5 + 5 + 5 + 4 + 1);
        assert_eq!(p.slot(4, 3), p.row_start(4) + 2);
    }
}
