//! Work shared by several threads without starting any: the calling thread takes one share
//! and the current rayon pool (the global one, or the one the caller runs in) the others.
//! Starting an OS thread cost 20–250 µs on the project's machine (a 2-core VM), as much as a
//! whole query at length 128 against a few hundred motions, and a scan would start two sets
//! per query (the first pass and the visits).

use std::sync::Mutex;

/// Runs `work` on `threads` threads (at least one: the caller's) and returns what each
/// returned, in no particular order. The shares must not wait on each other: when the pool is
/// busy a share may start only after the others have finished, so every share loops over work
/// taken from a shared cursor until none is left.
pub(crate) fn on_workers<R: Send>(threads: usize, work: impl Fn() -> R + Sync) -> Vec<R> {
    if threads <= 1 {
        return vec![work()];
    }
    let out = Mutex::new(Vec::with_capacity(threads));
    let push = |r: R| {
        if let Ok(mut out) = out.lock() {
            out.push(r);
        }
    };
    rayon::in_place_scope(|s| {
        for _ in 1..threads {
            s.spawn(|_| push(work()));
        }
        push(work());
    });
    out.into_inner().unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::on_workers;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn every_share_runs_and_together_they_take_all_the_work() {
        for threads in [1, 2, 3, 8] {
            let cursor = AtomicUsize::new(0);
            let shares = on_workers(threads, || {
                let mut mine = Vec::new();
                loop {
                    let at = cursor.fetch_add(1, Ordering::Relaxed);
                    if at >= 1000 {
                        break mine;
                    }
                    mine.push(at);
                }
            });
            assert_eq!(shares.len(), threads);
            let mut all: Vec<usize> = shares.into_iter().flatten().collect();
            all.sort_unstable();
            assert_eq!(all, (0..1000).collect::<Vec<_>>(), "{threads} threads");
        }
    }
}
