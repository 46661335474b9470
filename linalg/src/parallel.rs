//! Row blocks run on threads of their own.
//!
//! A large matrix's rows are split into a fixed number of contiguous blocks of about equal
//! entries ([`row_blocks`]), and each block runs on a scoped thread ([`for_blocks`]). The
//! split depends only on the matrix, never on the cores: a kernel that splits (a hybrid
//! Gauss–Seidel sweep, a scatter summed by block) gives the same bits on one thread as on
//! two, on any machine, so pinned iteration counts hold everywhere.
//!
//! The kernels are memory-bound, and the project's machine has two cores, so two blocks are
//! the split (`docs/fluid-3d.md`, "Both cores: row blocks", for what they gain). A block
//! starts a thread per call (tens of µs), so only matrices of at least [`PARALLEL_ENTRIES`]
//! entries are split; smaller ones stay one block.

use std::ops::Range;
use std::sync::{Mutex, OnceLock, PoisonError};

/// Blocks of a split matrix.
pub const BLOCKS: usize = 2;

/// Entries from which a matrix is split: below it a block's work (a few ns per entry) is
/// not much more than a thread's start.
pub const PARALLEL_ENTRIES: usize = 200_000;

/// Threads that run the blocks: the environment's `FSI_THREADS` if set (1 runs every block in
/// turn on the caller's thread), else the machine's cores; at most [`BLOCKS`].
pub fn threads() -> usize {
    static THREADS: OnceLock<usize> = OnceLock::new();
    *THREADS.get_or_init(|| {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let wanted = std::env::var("FSI_THREADS").ok().and_then(|v| v.trim().parse::<usize>().ok()).filter(|&t| t > 0).unwrap_or(cores);
        wanted.min(BLOCKS)
    })
}

/// Block boundaries of rows whose entries start at `row_ptr[i]` (`row_ptr.len()` = rows + 1):
/// [0, …, rows], one block below [`PARALLEL_ENTRIES`] entries, else [`BLOCKS`] blocks of about
/// equal entries.
pub fn row_blocks(row_ptr: &[usize]) -> Vec<usize> {
    let rows = row_ptr.len() - 1;
    let entries = row_ptr[rows] - row_ptr[0];
    if entries < PARALLEL_ENTRIES || rows < BLOCKS {
        return vec![0, rows];
    }
    let mut bounds = vec![0];
    for b in 1..BLOCKS {
        let target = row_ptr[0] + entries * b / BLOCKS;
        let split = row_ptr.partition_point(|&p| p < target).clamp(bounds[b - 1], rows);
        bounds.push(split);
    }
    bounds.push(rows);
    bounds
}

/// `data` cut at the block boundaries, `stride` values per row.
pub fn split_rows<'a, T>(data: &'a mut [T], stride: usize, bounds: &[usize]) -> Vec<&'a mut [T]> {
    assert_eq!(data.len(), stride * bounds[bounds.len() - 1], "data of the blocks' rows");
    let mut parts = Vec::with_capacity(bounds.len() - 1);
    let mut rest = data;
    for w in bounds.windows(2) {
        let (part, tail) = rest.split_at_mut(stride * (w[1] - w[0]));
        parts.push(part);
        rest = tail;
    }
    parts
}

/// Runs `f(block, part)` for each part, part 0 on the caller's thread and the others on
/// threads of their own (or all in turn when [`threads`] is 1, or on the caller's thread
/// when a thread cannot be started). A panic in a part reaches the caller.
pub fn run<P: Send>(parts: Vec<P>, f: impl Fn(usize, P) + Sync) {
    if parts.len() == 1 || threads() == 1 {
        for (b, part) in parts.into_iter().enumerate() {
            f(b, part);
        }
        return;
    }
    // Each part waits in its slot, so that a thread that cannot start leaves it there.
    let slots: Vec<Mutex<Option<P>>> = parts.into_iter().map(|p| Mutex::new(Some(p))).collect();
    let take = |b: usize| slots[b].lock().unwrap_or_else(PoisonError::into_inner).take();
    let (f, take) = (&f, &take);
    std::thread::scope(|scope| {
        let handles: Vec<_> = (1..slots.len()).filter_map(|b| std::thread::Builder::new().spawn_scoped(scope, move || take(b).map(|p| f(b, p))).ok()).collect();
        if let Some(p) = take(0) {
            f(0, p);
        }
        for h in handles {
            if let Err(panic) = h.join() {
                std::panic::resume_unwind(panic);
            }
        }
        for b in 1..slots.len() {
            if let Some(p) = take(b) {
                f(b, p);
            }
        }
    });
}

/// Runs `f(block, rows, part)` for each block, `part` being `data[stride·rows]` (`stride`
/// values per row), as [`run`] does.
pub fn for_blocks<T: Send>(data: &mut [T], stride: usize, bounds: &[usize], f: impl Fn(usize, Range<usize>, &mut [T]) + Sync) {
    if bounds.len() == 2 {
        // One block: no parts to collect (this runs in the solvers' inner loops).
        assert_eq!(data.len(), stride * bounds[1], "data of the blocks' rows");
        return f(0, 0..bounds[1], data);
    }
    let parts = split_rows(data, stride, bounds);
    run(parts, |b, part| f(b, bounds[b]..bounds[b + 1], part));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_matrices_stay_one_block() {
        assert_eq!(row_blocks(&[0, 3, 6, 9]), vec![0, 3]);
    }

    #[test]
    fn blocks_hold_about_equal_entries() {
        // 1000 rows, the first half 100 entries each, the second 900: the split falls where
        // the entries halve, not the rows.
        let mut row_ptr = vec![0];
        for i in 0..1000 {
            row_ptr.push(row_ptr[i] + if i < 500 { 100 } else { 900 });
        }
        let bounds = row_blocks(&row_ptr);
        assert_eq!(bounds.len(), BLOCKS + 1);
        assert_eq!((bounds[0], bounds[BLOCKS]), (0, 1000));
        for w in bounds.windows(2) {
            let entries = row_ptr[w[1]] - row_ptr[w[0]];
            assert!(entries.abs_diff(row_ptr[1000] / BLOCKS) <= 900, "{bounds:?}: a block of {entries} entries");
        }
    }

    #[test]
    fn every_row_is_visited_once_with_its_own_data() {
        let bounds = [0, 3, 7, 10];
        let mut data: Vec<usize> = vec![0; 2 * 10];
        for_blocks(&mut data, 2, &bounds, |b, rows, part| {
            assert_eq!(part.len(), 2 * rows.len());
            for (k, i) in rows.enumerate() {
                part[2 * k] = i;
                part[2 * k + 1] = b;
            }
        });
        let expected: Vec<usize> = (0..10).flat_map(|i| [i, if i < 3 { 0 } else if i < 7 { 1 } else { 2 }]).collect();
        assert_eq!(data, expected);
    }

    #[test]
    #[should_panic(expected = "block 1 failed")]
    fn a_panic_in_a_block_reaches_the_caller() {
        let mut data = vec![0.0; 4];
        for_blocks(&mut data, 1, &[0, 2, 4], |b, _, _| assert!(b != 1, "block {b} failed"));
    }
}
