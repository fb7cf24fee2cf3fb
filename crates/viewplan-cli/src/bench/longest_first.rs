//! Independent jobs on every rayon thread from one queue, the costliest first (the classic
//! longest-processing-time rule), results in the jobs' own order.
//!
//! Why not `par_iter`: rayon halves the job list and a thread works through its half in
//! order, so jobs next to each other in the list tend to run one after another on one
//! thread. Table I lists its runs object by object and method by method, and the rabbit's five
//! WS-1000 runs (some 20 s each, the table's longest) ran in a row on one thread while the
//! other had finished everything else 40 s earlier.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// `run` of every job, on all of rayon's threads, each thread taking the next job in
/// decreasing `cost` (ties in list order) when it is free. The result of job `i` is at `i`.
pub fn run_longest_first<J, R>(jobs: &[J], cost: impl Fn(&J) -> f64, run: impl Fn(&J) -> R + Sync) -> Vec<R>
where
    J: Sync,
    R: Send,
{
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    // Stable: equal costs keep the list's order.
    order.sort_by(|&a, &b| cost(&jobs[b]).total_cmp(&cost(&jobs[a])));
    let next = AtomicUsize::new(0);
    let results: Vec<Mutex<Option<R>>> = jobs.iter().map(|_| Mutex::new(None)).collect();
    let workers = rayon::current_num_threads().min(jobs.len());
    rayon::scope(|s| {
        for _ in 0..workers {
            s.spawn(|_| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(&i) = order.get(k) else { break };
                let r = run(&jobs[i]);
                *results[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
            });
        }
    });
    results
        .into_iter()
        .map(|m| {
            m.into_inner()
                .unwrap_or_else(|e| e.into_inner())
                .expect("every job was run")
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_job_runs_once_and_its_result_keeps_its_place() {
        let costs: Vec<u64> = (0..50).map(|i| (i * 37) % 23).collect();
        let jobs: Vec<usize> = (0..costs.len()).collect();
        for threads in [1, 2, 3] {
            let runs: Vec<AtomicUsize> = jobs.iter().map(|_| AtomicUsize::new(0)).collect();
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let out = pool.install(|| {
                run_longest_first(
                    &jobs,
                    |&i| costs[i] as f64,
                    |&i| {
                        runs[i].fetch_add(1, Ordering::Relaxed);
                        10 * i
                    },
                )
            });
            assert_eq!(out, jobs.iter().map(|i| 10 * i).collect::<Vec<_>>());
            assert!(runs.iter().all(|c| c.load(Ordering::Relaxed) == 1));
        }
    }

    #[test]
    fn one_thread_takes_the_costliest_first_ties_in_list_order() {
        let jobs = [(0, 1.0), (1, 5.0), (2, 1.0), (3, 9.0), (4, 5.0)];
        let started = Mutex::new(Vec::new());
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        pool.install(|| {
            run_longest_first(&jobs, |j| j.1, |j| started.lock().unwrap().push(j.0));
        });
        assert_eq!(started.into_inner().unwrap(), vec![3, 1, 4, 0, 2]);
    }

    #[test]
    fn no_jobs_no_results() {
        let none: [u8; 0] = [];
        assert!(run_longest_first(&none, |_| 0.0, |&j| j).is_empty());
    }
}
