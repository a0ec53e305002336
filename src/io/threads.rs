//! Passes over long columns split over two threads natively (one thread in WebAssembly, where the import
//! runs on the page's thread).

/// Columns shorter than this are not split: the threads' hand-over would cost more than the pass.
const SPLIT_FROM: usize = 1 << 16;

/// `(a(), b())`, on two threads natively.
pub(crate) fn join<A: Send, B: Send>(a: impl FnOnce() -> A + Send, b: impl FnOnce() -> B + Send) -> (A, B) {
    #[cfg(not(target_arch = "wasm32"))]
    {
        rayon::join(a, b)
    }
    #[cfg(target_arch = "wasm32")]
    {
        (a(), b())
    }
}

/// Applies `f` to every value of `column`, the two halves of a long column on two threads natively.
pub(crate) fn map_in_place(column: &mut [f64], f: impl Fn(f64) -> f64 + Sync) {
    let pass = |part: &mut [f64]| {
        for v in part.iter_mut() {
            *v = f(*v);
        }
    };
    if column.len() < SPLIT_FROM {
        pass(column);
        return;
    }
    let (a, b) = column.split_at_mut(column.len() / 2);
    join(|| pass(a), || pass(b));
}
