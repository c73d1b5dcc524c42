//! What `spacearm simulate` writes: the CSV tables ([`table`]), the PNG
//! figures ([`figures`], drawn with [`plots`]) and the 3-D replay page
//! ([`replay`]); each file of `simulate` and of a study's end is a [`Job`]
//! of [`run_longest_first`].

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

pub mod figures;
pub mod plots;
pub mod replay;
pub mod table;

/// One piece of independent work of [`run_longest_first`].
pub struct Job<'a, T> {
    /// Its estimated work, in a unit common to the jobs run together (the
    /// output files: the numbers a file writes or draws).
    pub cost: usize,
    /// The work.
    pub run: Box<dyn FnOnce() -> T + Send + 'a>,
}

impl<'a, T> Job<'a, T> {
    /// The job `run` of estimated work `cost`.
    pub fn new(cost: usize, run: impl FnOnce() -> T + Send + 'a) -> Self {
        Job {
            cost,
            run: Box::new(run),
        }
    }
}

/// Runs `jobs` on `threads` threads (the caller's and `threads - 1` more,
/// at most one per job), the costliest first, each thread taking the next
/// when it has finished one (longest processing time first: the threads
/// end close together); returns each job's result, or `Err` if it
/// panicked, in the order of `jobs`.
pub fn run_longest_first<T: Send>(threads: usize, jobs: Vec<Job<'_, T>>) -> Vec<std::thread::Result<T>> {
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(jobs[i].cost));
    let work: Vec<_> = jobs.into_iter().map(|j| Mutex::new(Some(j.run))).collect();
    let results: Vec<Mutex<Option<std::thread::Result<T>>>> = work.iter().map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let worker = || {
        while let Some(&i) = order.get(next.fetch_add(1, Ordering::Relaxed)) {
            let run = lock(&work[i]).take().expect("each job is taken once");
            *lock(&results[i]) = Some(catch_unwind(AssertUnwindSafe(run)));
        }
    };
    std::thread::scope(|scope| {
        for _ in 1..threads.min(order.len()) {
            scope.spawn(worker);
        }
        worker();
    });
    results
        .into_iter()
        .map(|r| {
            r.into_inner()
                .unwrap_or_else(|e| e.into_inner())
                .expect("every job ran")
        })
        .collect()
}

/// The value behind `m`, also after a panic while it was held (a job's
/// panic is caught outside the lock, so none is).
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Jobs of costs `costs` that record the order they start in; the job
    /// of cost 7 panics.
    fn jobs<'a>(costs: &[usize], started: &'a Mutex<Vec<usize>>) -> Vec<Job<'a, usize>> {
        costs
            .iter()
            .map(|&cost| {
                Job::new(cost, move || {
                    started.lock().unwrap().push(cost);
                    assert_ne!(cost, 7, "the job of cost 7 fails");
                    cost * 10
                })
            })
            .collect()
    }

    /// One thread runs the costliest first; on any number of threads every
    /// job runs once, the results come back in the order of the jobs, and a
    /// panic is that job's `Err`.
    #[test]
    fn jobs_run_costliest_first_and_return_in_order() {
        let costs = [3, 9, 7, 1, 5];
        for threads in [1, 2, 3, 8] {
            let started = Mutex::new(Vec::new());
            let results = run_longest_first(threads, jobs(&costs, &started));
            let values: Vec<_> = results.iter().map(|r| r.as_ref().ok().copied()).collect();
            assert_eq!(
                values,
                [Some(30), Some(90), None, Some(10), Some(50)],
                "{threads} threads"
            );
            let mut started = started.into_inner().unwrap();
            if threads == 1 {
                assert_eq!(started, [9, 7, 5, 3, 1]);
            }
            started.sort();
            assert_eq!(started, [1, 3, 5, 7, 9], "{threads} threads");
        }
    }
}
