//! Persistent worker threads for the parallel (Jacobi) mode. Started once per run, at most
//! one fewer than the cores; each waits on its channel for its share of the group's jobs, runs
//! them and reports back. Spawning a thread per component and iteration cost more than a 1D
//! component's whole step (tens of µs, milliseconds on a loaded machine).
//!
//! A job borrows the component it steps, so it is not 'static. `Workers::run` erases the
//! borrow's lifetime to send it, and is sound because it does not return before every job it
//! sent has reported back, a panicking one included (`catch_unwind` in the worker). The
//! borrows thus outlive every use, as with `std::thread::scope`.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::mpsc::{channel, Receiver, Sender, TryRecvError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// A job for [`Workers::run`]: it may borrow what outlives the call.
pub type Job<'a, T> = Box<dyn FnOnce() -> T + Send + 'a>;

pub struct Workers<T: Send + 'static> {
    jobs: Vec<Sender<Vec<(usize, Job<'static, T>)>>>,
    done: Receiver<(usize, std::thread::Result<T>)>,
    handles: Vec<JoinHandle<()>>,
    /// Whether there are cores enough for the workers to wait spinning.
    spin: bool,
}

/// How long a waiting thread spins before it blocks. A blocked thread's wake-up took 100–400
/// µs on this virtual machine (its idle core halts), more than a 1D component's step; within
/// a coupling step the next iteration comes sooner than that.
const SPIN: Duration = Duration::from_micros(200);

/// Receives from `channel`, spinning for up to `SPIN` first when `spin` is set.
fn receive<M>(channel: &Receiver<M>, spin: bool) -> Option<M> {
    if spin {
        let start = Instant::now();
        // The clock is read every 64 tries: reading it each time cost more than the tries.
        'spinning: loop {
            for _ in 0..64 {
                match channel.try_recv() {
                    Ok(m) => return Some(m),
                    Err(TryRecvError::Empty) => std::hint::spin_loop(),
                    Err(TryRecvError::Disconnected) => return None,
                }
            }
            if start.elapsed() >= SPIN {
                break 'spinning;
            }
        }
    }
    channel.recv().ok()
}

impl<T: Send + 'static> Workers<T> {
    /// Threads for `members` jobs at a time: one fewer than the jobs (the caller runs its
    /// share) and than this machine's cores, so that none waits for a core; each thread runs
    /// its share of the jobs one after the other.
    pub fn new(members: usize) -> std::io::Result<Self> {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let n = members.saturating_sub(1).min(cores.saturating_sub(1));
        let spin = n + 1 <= cores;
        let (report, done) = channel();
        let mut jobs = Vec::with_capacity(n);
        let mut handles = Vec::with_capacity(n);
        for k in 0..n {
            let (send, batches) = channel::<Vec<(usize, Job<'static, T>)>>();
            let report = report.clone();
            let handle = std::thread::Builder::new().name(format!("components-{k}")).spawn(move || {
                while let Some(batch) = receive(&batches, spin) {
                    for (slot, job) in batch {
                        if report.send((slot, catch_unwind(AssertUnwindSafe(job)))).is_err() {
                            return;
                        }
                    }
                }
            })?;
            jobs.push(send);
            handles.push(handle);
        }
        Ok(Workers { jobs, done, handles, spin })
    }

    /// Runs the jobs, job k on thread k mod (workers + 1), thread 0 being the caller's, and
    /// returns every result in order; a job that panicked gives `Err`.
    pub fn run<'a>(&self, jobs: Vec<Job<'a, T>>) -> Vec<std::thread::Result<T>> {
        let threads = self.jobs.len() + 1;
        let count = jobs.len();
        let mut results: Vec<Option<std::thread::Result<T>>> = (0..count).map(|_| None).collect();
        let mut mine = Vec::new();
        let mut batches: Vec<Vec<(usize, Job<'static, T>)>> = (0..self.jobs.len()).map(|_| Vec::new()).collect();
        for (slot, job) in jobs.into_iter().enumerate() {
            match slot % threads {
                0 => mine.push((slot, job)),
                k => {
                    // SAFETY: the job's borrows live for 'a, and this function returns only
                    // after the job has run and reported (below), so it is never used after
                    // 'a ends.
                    let job: Job<'static, T> = unsafe { std::mem::transmute::<Job<'a, T>, Job<'static, T>>(job) };
                    batches[k - 1].push((slot, job));
                }
            }
        }
        let mut sent = 0;
        for (k, batch) in batches.into_iter().enumerate() {
            let size = batch.len();
            if size == 0 {
                continue;
            }
            let slots: Vec<usize> = batch.iter().map(|(s, _)| *s).collect();
            if self.jobs[k].send(batch).is_err() {
                slots.into_iter().for_each(|s| results[s] = Some(Err(Box::new("a worker thread has ended"))));
            } else {
                sent += size;
            }
        }
        for (slot, job) in mine {
            results[slot] = Some(catch_unwind(AssertUnwindSafe(job)));
        }
        for _ in 0..sent {
            // Every worker holds a clone of the report channel, so this returns only with a
            // report or once every worker has ended (and dropped the jobs it held).
            match receive(&self.done, self.spin) {
                Some((slot, result)) => results[slot] = Some(result),
                None => break,
            }
        }
        results.into_iter().map(|r| r.unwrap_or_else(|| Err(Box::new("a worker thread ended without reporting")))).collect()
    }
}

impl<T: Send + 'static> Drop for Workers<T> {
    fn drop(&mut self) {
        self.jobs.clear();
        for h in self.handles.drain(..) {
            let _ = h.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jobs_borrow_their_data_run_at_once_and_report_in_order_panics_included() {
        let workers = Workers::<usize>::new(3).unwrap();
        let mut data = vec![1usize, 2, 3];
        for round in 0..100 {
            let jobs: Vec<Job<usize>> = data.iter_mut().map(|d| Box::new(move || { *d += 1; *d }) as Job<usize>).collect();
            let results: Vec<usize> = workers.run(jobs).into_iter().map(|r| r.unwrap()).collect();
            assert_eq!(results, vec![2 + round, 3 + round, 4 + round]);
        }
        let jobs: Vec<Job<usize>> = vec![Box::new(|| 7), Box::new(|| panic!("a component panicked")), Box::new(|| 9)];
        let results = workers.run(jobs);
        assert_eq!(*results[0].as_ref().unwrap(), 7);
        assert!(results[1].is_err());
        assert_eq!(*results[2].as_ref().unwrap(), 9);
        // The pool still works after a panic.
        let results = workers.run(vec![Box::new(|| 1), Box::new(|| 2)]);
        assert_eq!(results.into_iter().map(|r| r.unwrap()).collect::<Vec<_>>(), vec![1, 2]);
    }
}
