//! Ordered parallel work over blocks: blocks run concurrently (native threads), their results are consumed
//! strictly in block order, so sums come out bit-identical for any thread count.

use std::sync::atomic::Ordering;

use super::eemd::RunControl;

/// Runs `work(b)` for `b in 0..blocks` and hands each result to `take(b, result)` in increasing `b`.
/// Returns `Err(blocks_done)` if cancelled between waves.
pub(crate) fn for_each_block_in_order<T: Send>(
    blocks: usize,
    control: &RunControl,
    work: impl Fn(usize) -> T + Sync,
    mut take: impl FnMut(usize, T),
) -> Result<(), usize> {
    let cancelled = || control.cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    #[cfg(not(target_arch = "wasm32"))]
    {
        use rayon::prelude::*;
        let pool = rayon::ThreadPoolBuilder::new().num_threads(control.threads).build();
        let wave = pool.as_ref().map_or(1, |p| p.current_num_threads().max(1));
        let mut start = 0;
        while start < blocks {
            if cancelled() {
                return Err(start);
            }
            // A wave at a time keeps memory bounded to one result per thread.
            let end = (start + wave).min(blocks);
            let results: Vec<T> = match &pool {
                Ok(pool) => pool.install(|| (start..end).into_par_iter().map(&work).collect()),
                Err(_) => (start..end).map(&work).collect(),
            };
            for (b, r) in (start..end).zip(results) {
                take(b, r);
            }
            start = end;
        }
    }
    #[cfg(target_arch = "wasm32")]
    for b in 0..blocks {
        if cancelled() {
            return Err(b);
        }
        take(b, work(b));
    }
    Ok(())
}
