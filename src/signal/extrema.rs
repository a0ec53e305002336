//! Local extrema (plateaus counted once, at their centre), zero crossings, and the end conditions that turn
//! extrema into envelope knots.

use serde::{Deserialize, Serialize};

/// How the envelopes are continued past the first and last extremum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum EndRule {
    /// Wu and Huang (2009), as libeemd: the end sample is a knot whose value is the linear extrapolation of the
    /// two nearest extrema, or the end sample's own value where that lies outside the extrapolation.
    #[default]
    Extrapolate,
    /// Rilling et al. (2003), as PyEMD: the two nearest extrema on each side are mirrored about the end
    /// extremum or the end sample.
    Mirror,
}

/// Indices of the local maxima and minima of `s`, endpoints excluded; a run of equal values that is an
/// extremum counts once, at its centre (rounded down).
pub fn find_extrema_into(s: &[f64], maxima: &mut Vec<usize>, minima: &mut Vec<usize>) {
    let mut buffer = Extrema::default();
    buffer.scan(s);
    maxima.clear();
    maxima.extend_from_slice(buffer.maxima());
    minima.clear();
    minima.extend_from_slice(buffer.minima());
}

/// The branch-free scan runs when the last signal scanned had an extremum at least every this many samples.
const DENSE_SPACING: usize = 8;

/// Extrema of one signal, in buffers that keep their size between calls (the sifting hot path), and, when the
/// scan counted them on the way, its zero crossings.
#[derive(Debug, Default, Clone)]
pub struct Extrema {
    /// Positions of the maxima in `max[..maxima]`, of the minima in `min[..minima]`; the buffers stay as long
    /// as the longest signal scanned (the branch-free scan writes a candidate at every sample).
    max: Vec<usize>,
    min: Vec<usize>,
    maxima: usize,
    minima: usize,
    crossings: Option<usize>,
}

impl Extrema {
    pub fn maxima(&self) -> &[usize] {
        &self.max[..self.maxima]
    }

    pub fn minima(&self) -> &[usize] {
        &self.min[..self.minima]
    }

    /// Zero crossings of the signal last scanned, as [`zero_crossings`] counts them, when the scan counted
    /// them (the branch-free scan does, at almost no cost); `None` after the plain scan.
    pub fn zero_crossings(&self) -> Option<usize> {
        self.crossings
    }

    /// Finds the extrema of `s`, by whichever scan is faster for it; both give the same extrema.
    ///
    /// The plain scan, sample by sample, mispredicts a branch about once an extremum; the branch-free scan
    /// ([`Self::scan_strict`]) costs the same for every sample however many extrema there are. So the
    /// branch-free scan pays where extrema are dense (the first IMFs, an extremum every 2-3 samples) and the
    /// plain scan wins where they are sparse. The last signal scanned decides, since successive siftings of one
    /// IMF have about the same extrema.
    pub fn scan(&mut self, s: &[f64]) {
        if self.max.len() < s.len() {
            self.max.resize(s.len(), 0);
            self.min.resize(s.len(), 0);
        }
        let dense = (self.maxima + self.minima).saturating_mul(DENSE_SPACING) >= s.len();
        if !(dense && self.scan_strict(s)) {
            self.crossings = None;
            self.scan_plateaus(s);
        }
    }

    /// The branch-free scan: strict extrema (greater or less than both neighbours) and the zero crossings, in
    /// one pass that writes every sample as a candidate and advances a count by 0 or 1. Returns `false`
    /// (leaving no result) where two neighbours are equal or a value is NaN: there a plateau's centre is
    /// wanted, which only the plain scan finds.
    fn scan_strict(&mut self, s: &[f64]) -> bool {
        let n = s.len();
        if n < 3 {
            return false;
        }
        let (max, min) = (&mut self.max[..n], &mut self.min[..n]);
        let (mut maxima, mut minima) = (0usize, 0usize);
        let (mut flat, mut unsigned) = (false, zero_or_nan(s[0]));
        let mut changes = 0u64;
        for (i, w) in s.windows(3).enumerate() {
            let (a, b, c) = (w[0], w[1], w[2]);
            let (rise, fall) = (b > a, b < a);
            let (next_rise, next_fall) = (c > b, c < b);
            max[maxima] = i + 1;
            maxima += usize::from(rise & next_fall);
            min[minima] = i + 1;
            minima += usize::from(fall & next_rise);
            flat |= !(rise | fall);
            unsigned |= zero_or_nan(b);
            changes += (a.to_bits() ^ b.to_bits()) >> 63;
        }
        let (y, z) = (s[n - 2], s[n - 1]);
        flat |= !((z > y) | (z < y));
        if flat {
            return false;
        }
        unsigned |= zero_or_nan(z);
        changes += (y.to_bits() ^ z.to_bits()) >> 63;
        (self.maxima, self.minima) = (maxima, minima);
        self.crossings = Some(if unsigned { zero_crossings_skipping_zeros(s) } else { changes as usize });
        true
    }

    /// The plain scan, sample by sample: plateaus count once, at their centre.
    fn scan_plateaus(&mut self, s: &[f64]) {
        let (mut maxima, mut minima) = (0usize, 0usize);
        let mut direction = 0i8;
        let mut run_start = 0usize;
        for i in 1..s.len() {
            let (a, b) = (s[i - 1], s[i]);
            if b > a {
                if direction < 0 {
                    self.min[minima] = (run_start + i - 1) / 2;
                    minima += 1;
                }
                direction = 1;
                run_start = i;
            } else if b < a {
                if direction > 0 {
                    self.max[maxima] = (run_start + i - 1) / 2;
                    maxima += 1;
                }
                direction = -1;
                run_start = i;
            }
        }
        (self.maxima, self.minima) = (maxima, minima);
    }
}

/// Sign changes of `s` (zeros are skipped, so `+ 0 -` counts once).
///
/// Where no value is zero (or NaN), as after a sifting almost always, a crossing is a pair of neighbours on
/// opposite sides of zero, i.e. with different sign bits: each pair is counted on its own, in one pass the
/// compiler vectorises. (Comparing `a > 0.0` with `b > 0.0` took twice as long as the sign bits' exclusive or,
/// 15 against 6.6 us for 20 000 values in a scratch timing; docs/perf.md.) The sign carried from value to value across zeros
/// ([`zero_crossings_skipping_zeros`]) is a chain of dependent steps that took a sixth of the S-number sifting;
/// it counts only signals with a zero.
pub fn zero_crossings(s: &[f64]) -> usize {
    let (mut changes, mut unsigned) = (0u64, false);
    if let (Some(head), Some(tail)) = (s.get(..s.len().saturating_sub(1)), s.get(1..)) {
        for (a, b) in head.iter().zip(tail) {
            changes += (a.to_bits() ^ b.to_bits()) >> 63;
            unsigned |= zero_or_nan(*b);
        }
    }
    if unsigned || s.first().copied().is_some_and(zero_or_nan) {
        zero_crossings_skipping_zeros(s)
    } else {
        changes as usize
    }
}

/// A value with no sign (zero of either sign, or NaN).
fn zero_or_nan(v: f64) -> bool {
    (v == 0.0) | v.is_nan()
}

/// [`zero_crossings`] for any signal: the last nonzero sign carried from value to value.
fn zero_crossings_skipping_zeros(s: &[f64]) -> usize {
    let mut last = 0i8;
    let mut count = 0;
    for &v in s {
        let sign = (v > 0.0) as i8 - (v < 0.0) as i8;
        count += usize::from((last != 0) & (sign != 0) & (sign != last));
        last = if sign != 0 { sign } else { last };
    }
    count
}

/// Envelope knots (positions in samples, values) for the maxima (`upper = true`) or minima of `s`.
/// Needs at least one maximum and one minimum.
pub fn knots_into(
    s: &[f64],
    maxima: &[usize],
    minima: &[usize],
    upper: bool,
    rule: EndRule,
    kx: &mut Vec<f64>,
    ky: &mut Vec<f64>,
) {
    kx.clear();
    ky.clear();
    match rule {
        EndRule::Extrapolate => extrapolated_knots(s, if upper { maxima } else { minima }, upper, kx, ky),
        EndRule::Mirror => mirrored_knots(s, maxima, minima, upper, kx, ky),
    }
}

fn extrapolated_knots(s: &[f64], ext: &[usize], upper: bool, kx: &mut Vec<f64>, ky: &mut Vec<f64>) {
    let n = s.len();
    let last = (n - 1) as f64;
    // The extrapolation wins where it lies beyond the end sample (above it for maxima, below for minima).
    let pick = |end_value: f64, extrapolated: f64| {
        if (upper && extrapolated > end_value) || (!upper && extrapolated < end_value) {
            extrapolated
        } else {
            end_value
        }
    };
    let line = |i: usize, j: usize, at: f64| {
        let (xi, xj) = (i as f64, j as f64);
        s[i] + (s[j] - s[i]) * (at - xi) / (xj - xi)
    };
    let m = ext.len();
    let left = if m >= 2 { pick(s[0], line(ext[0], ext[1], 0.0)) } else { s[0] };
    let right = if m >= 2 { pick(s[n - 1], line(ext[m - 2], ext[m - 1], last)) } else { s[n - 1] };
    kx.push(0.0);
    ky.push(left);
    for &i in ext {
        kx.push(i as f64);
        ky.push(s[i]);
    }
    kx.push(last);
    ky.push(right);
}

/// Rilling's mirror with two symmetric extrema on each side.
fn mirrored_knots(s: &[f64], imax: &[usize], imin: &[usize], upper: bool, kx: &mut Vec<f64>, ky: &mut Vec<f64>) {
    const NB: usize = 2;
    let n = s.len();
    let (nmax, nmin) = (imax.len(), imin.len());
    let rev = |v: &[usize]| v.iter().rev().copied().collect::<Vec<usize>>();
    let take = |v: &[usize], a: usize, b: usize| v[a.min(v.len())..b.min(v.len()).max(a.min(v.len()))].to_vec();

    // Left side: which extrema are mirrored, and about which sample.
    let (mut lmax, mut lmin, mut lsym);
    if imax[0] < imin[0] {
        if s[0] > s[imin[0]] {
            (lmax, lmin, lsym) = (rev(&take(imax, 1, NB + 1)), rev(&take(imin, 0, NB)), imax[0]);
        } else {
            let mut m = rev(&take(imin, 0, NB - 1));
            m.push(0);
            (lmax, lmin, lsym) = (rev(&take(imax, 0, NB)), m, 0);
        }
    } else if s[0] < s[imax[0]] {
        (lmax, lmin, lsym) = (rev(&take(imax, 0, NB)), rev(&take(imin, 1, NB + 1)), imin[0]);
    } else {
        let mut m = rev(&take(imax, 0, NB - 1));
        m.push(0);
        (lmax, lmin, lsym) = (m, rev(&take(imin, 0, NB)), 0);
    }
    // Right side.
    let (mut rmax, mut rmin, mut rsym);
    if imax[nmax - 1] < imin[nmin - 1] {
        if s[n - 1] < s[imax[nmax - 1]] {
            (rmax, rmin, rsym) = (
                rev(&take(imax, nmax.saturating_sub(NB), nmax)),
                rev(&take(imin, nmin.saturating_sub(NB + 1), nmin - 1)),
                imin[nmin - 1],
            );
        } else {
            let mut m = take(imax, (nmax + 1).saturating_sub(NB), nmax);
            m.push(n - 1);
            (rmax, rmin, rsym) = (rev(&m), rev(&take(imin, nmin.saturating_sub(NB), nmin)), n - 1);
        }
    } else if s[n - 1] > s[imin[nmin - 1]] {
        (rmax, rmin, rsym) = (
            rev(&take(imax, nmax.saturating_sub(NB + 1), nmax - 1)),
            rev(&take(imin, nmin.saturating_sub(NB), nmin)),
            imax[nmax - 1],
        );
    } else {
        let mut m = take(imin, (nmin + 1).saturating_sub(NB), nmin);
        m.push(n - 1);
        (rmax, rmin, rsym) = (rev(&take(imax, nmax.saturating_sub(NB), nmax)), rev(&m), n - 1);
    }
    for (v, all) in [(&mut lmax, imax), (&mut lmin, imin), (&mut rmax, imax), (&mut rmin, imin)] {
        if v.is_empty() {
            *v = all.to_vec();
        }
    }
    let mirror = |about: usize, v: &[usize]| v.iter().map(|&i| 2.0 * about as f64 - i as f64).collect::<Vec<f64>>();
    // If the mirrored points do not reach past the ends, mirror about the end sample instead.
    if mirror(lsym, &lmin)[0] > 0.0 || mirror(lsym, &lmax)[0] > 0.0 {
        if lsym == imax[0] {
            lmax = rev(&take(imax, 0, NB));
        } else {
            lmin = rev(&take(imin, 0, NB));
        }
        lsym = 0;
    }
    let last = (n - 1) as f64;
    if *mirror(rsym, &rmin).last().unwrap() < last || *mirror(rsym, &rmax).last().unwrap() < last {
        if rsym == imax[nmax - 1] {
            rmax = rev(&take(imax, nmax.saturating_sub(NB), nmax));
        } else {
            rmin = rev(&take(imin, nmin.saturating_sub(NB), nmin));
        }
        rsym = n - 1;
    }
    let (left, inner, right) = if upper { (&lmax, imax, &rmax) } else { (&lmin, imin, &rmin) };
    let points = mirror(lsym, left)
        .into_iter()
        .zip(left.iter().map(|&i| s[i]))
        .chain(inner.iter().map(|&i| (i as f64, s[i])))
        .chain(mirror(rsym, right).into_iter().zip(right.iter().map(|&i| s[i])));
    for (x, y) in points {
        // Keep the knots strictly increasing (a mirrored end sample can coincide with its neighbour).
        if kx.last().is_none_or(|&l| x > l) {
            kx.push(x);
            ky.push(y);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn extrema(s: &[f64]) -> (Vec<usize>, Vec<usize>) {
        let (mut a, mut b) = (Vec::new(), Vec::new());
        find_extrema_into(s, &mut a, &mut b);
        (a, b)
    }

    /// A reproducible stream of values uniform in [-0.5, 0.5) (a 64-bit linear congruential generator).
    fn centred_uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        }
    }

    #[test]
    fn plateaus_count_once_at_their_centre() {
        assert_eq!(extrema(&[0.0, 1.0, 0.0, -1.0, 0.0]), (vec![1], vec![3]));
        assert_eq!(extrema(&[0.0, 2.0, 2.0, 2.0, 0.0, 0.0, 1.0]), (vec![2], vec![4]));
        assert_eq!(extrema(&[0.0, 1.0, 1.0, 2.0, 3.0]), (vec![], vec![]), "a shelf on a rise is no extremum");
        assert_eq!(extrema(&[1.0, 1.0, 0.0, 1.0, 1.0]), (vec![], vec![2]), "end plateaus are not extrema");
        assert_eq!(extrema(&[]), (vec![], vec![]));
    }

    #[test]
    fn the_pairwise_count_agrees_with_the_carried_sign() {
        let mut next = centred_uniform(99);
        for n in [0, 1, 2, 3, 17, 1000] {
            for zeros in [0.0, 0.05, 0.5] {
                let s: Vec<f64> = (0..n)
                    .map(|_| {
                        let v = next();
                        if v.abs() < zeros / 2.0 {
                            0.0
                        } else {
                            v
                        }
                    })
                    .collect();
                assert_eq!(zero_crossings(&s), zero_crossings_skipping_zeros(&s), "n={n} zeros={zeros}");
            }
        }
        assert_eq!(zero_crossings(&[1.0, f64::NAN, -1.0]), 1);
        assert_eq!(zero_crossings(&[0.0, 1.0, -1.0]), 1);
        assert_eq!(zero_crossings(&[-0.0, 1.0, -1.0, 2.0]), 2);
    }

    #[test]
    fn the_branch_free_scan_agrees_with_the_plain_scan() {
        // Noise (no plateaus: the branch-free scan decides), quantised noise (plateaus: the plain scan
        // decides), values with zeros, and a NaN.
        let mut next = centred_uniform(12345);
        for n in [0, 1, 2, 3, 4, 5, 63, 64, 65, 1000] {
            for quantum in [0.0, 0.25, 1.0] {
                let mut s: Vec<f64> = (0..n)
                    .map(|_| {
                        let v = next();
                        if quantum > 0.0 {
                            (v / quantum).round() * quantum
                        } else {
                            v
                        }
                    })
                    .collect();
                if n == 65 && quantum == 1.0 {
                    s[30] = f64::NAN;
                }
                let mut fast = Extrema::default();
                fast.max.resize(n, 0);
                fast.min.resize(n, 0);
                let strict = fast.scan_strict(&s);
                let mut plain = Extrema::default();
                plain.max.resize(n, 0);
                plain.min.resize(n, 0);
                plain.scan_plateaus(&s);
                let flat = s.windows(2).any(|w| !((w[1] > w[0]) | (w[1] < w[0])));
                assert_eq!(strict, n >= 3 && !flat, "n={n} q={quantum}");
                if strict {
                    assert_eq!((fast.maxima(), fast.minima()), (plain.maxima(), plain.minima()), "n={n} q={quantum}");
                    assert_eq!(fast.zero_crossings(), Some(zero_crossings(&s)), "n={n} q={quantum}");
                }
                // And through `scan`, which picks the branch-free scan after a dense signal.
                let mut picked = Extrema::default();
                picked.scan(&s);
                picked.scan(&s);
                assert_eq!((picked.maxima(), picked.minima()), (plain.maxima(), plain.minima()), "n={n} q={quantum}");
            }
        }
    }

    #[test]
    fn zero_crossings_skip_zeros() {
        assert_eq!(zero_crossings(&[1.0, -1.0, 1.0]), 2);
        assert_eq!(zero_crossings(&[1.0, 0.0, 0.0, -1.0, 0.0, -2.0]), 1);
        assert_eq!(zero_crossings(&[0.0, 0.0]), 0);
    }

    #[test]
    fn extrapolated_ends_follow_the_two_nearest_extrema() {
        // Maxima at 2 (value 3) and 6 (value 5): the line reaches 2 at sample 0, above s[0] = 0.
        let s = [0.0, 1.0, 3.0, 1.0, 2.0, 4.0, 5.0, 4.0, 4.5];
        let (max, min) = extrema(&s);
        assert_eq!((max.clone(), min.clone()), (vec![2, 6], vec![3, 7]));
        let (mut kx, mut ky) = (Vec::new(), Vec::new());
        knots_into(&s, &max, &min, true, EndRule::Extrapolate, &mut kx, &mut ky);
        assert_eq!(kx, vec![0.0, 2.0, 6.0, 8.0]);
        assert_eq!(ky, vec![2.0, 3.0, 5.0, 6.0]);
        // Minima 1 at 3 and 4 at 7: the line gives -1.25 at 0 (below s[0]) and 4.75 at 8, above s[8] = 4.5.
        knots_into(&s, &max, &min, false, EndRule::Extrapolate, &mut kx, &mut ky);
        assert_eq!(ky, vec![-1.25, 1.0, 4.0, 4.5]);
    }

    #[test]
    fn mirrored_knots_reach_past_both_ends_and_increase() {
        let s: Vec<f64> = (0..200).map(|i| (i as f64 * 0.21).sin() + 0.3 * (i as f64 * 0.05).cos()).collect();
        let (max, min) = extrema(&s);
        for upper in [true, false] {
            let (mut kx, mut ky) = (Vec::new(), Vec::new());
            knots_into(&s, &max, &min, upper, EndRule::Mirror, &mut kx, &mut ky);
            assert!(kx[0] <= 0.0 && *kx.last().unwrap() >= 199.0, "{kx:?}");
            assert!(kx.windows(2).all(|w| w[1] > w[0]));
            assert_eq!(kx.len(), ky.len());
        }
    }
}
