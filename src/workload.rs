//! Reproducible inputs for benchmarks, shared by `cwi bench` and the browser benchmark, so that native and
//! WebAssembly figures measure the same work.

use crate::signal::noise::standard_normal_into;

/// A stand-in for a measured record, 0.25 m sampling, in m: contact-wire sag between droppers every
/// 8.25 m, a long-wave irregularity, 1 mm sensor noise and a spike every 997 samples.
pub fn cwi_like(n: usize) -> Vec<f64> {
    let mut noise = vec![0.0; n];
    standard_normal_into(2020, 0, &mut noise);
    (0..n)
        .map(|i| {
            let x = i as f64 * 0.25;
            let u = (x / 8.25).fract();
            let spike = if i % 997 == 500 { 0.2 } else { 0.0 };
            -0.08 * u * (1.0 - u)
                + 0.008 * libm::sin(x / 130.0)
                + 0.003 * libm::cos(x / 37.0)
                + 0.001 * noise[i]
                + spike
        })
        .collect()
}
