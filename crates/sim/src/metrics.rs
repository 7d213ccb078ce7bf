//! Tracking and chattering metrics of SPEC E8/E9: RMS and max error (whole run and per
//! cycle), total variation and sign changes of the robust input, and its power fraction
//! above a cut-off frequency.

/// Root mean square of `x` (0 for an empty slice).
#[must_use]
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// Largest |x_i| (0 for an empty slice).
#[must_use]
pub fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// RMS of `x` over consecutive windows of `samples_per_cycle` samples (the last, partial
/// window is dropped). Empty when `samples_per_cycle` is 0.
#[must_use]
pub fn per_cycle_rms(x: &[f64], samples_per_cycle: usize) -> Vec<f64> {
    if samples_per_cycle == 0 {
        return Vec::new();
    }
    x.chunks_exact(samples_per_cycle).map(rms).collect()
}

/// Total variation per second Σ|u_{k+1} − u_k| / T of a signal sampled every `dt` seconds.
#[must_use]
pub fn total_variation_rate(u: &[f64], dt: f64) -> f64 {
    if u.len() < 2 || !(dt > 0.0) {
        return 0.0;
    }
    let tv: f64 = u.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
    tv / ((u.len() - 1) as f64 * dt)
}

/// Total variation per second of a series sampled every `dt` (sample k at t = k·dt), inside
/// and outside the window [t0, t1]: (inside, outside). An increment counts where its first
/// sample lies. SPEC E9 compares the chattering near the collision window with the rest.
#[must_use]
pub fn windowed_total_variation_rate(u: &[f64], dt: f64, window: (f64, f64)) -> (f64, f64) {
    let (mut inside, mut outside, mut n_in, mut n_out) = (0.0, 0.0, 0usize, 0usize);
    for (k, w) in u.windows(2).enumerate() {
        let d = (w[1] - w[0]).abs();
        let t = k as f64 * dt;
        if t >= window.0 && t <= window.1 {
            inside += d;
            n_in += 1;
        } else {
            outside += d;
            n_out += 1;
        }
    }
    (
        inside / (n_in.max(1) as f64 * dt),
        outside / (n_out.max(1) as f64 * dt),
    )
}

/// Sign changes per second of a signal sampled every `dt` (zeros do not count as a sign).
#[must_use]
pub fn sign_changes_per_second(u: &[f64], dt: f64) -> f64 {
    if u.len() < 2 || !(dt > 0.0) {
        return 0.0;
    }
    let mut last = 0.0_f64;
    let mut changes = 0usize;
    for &v in u {
        if v != 0.0 {
            if last != 0.0 && v.signum() != last.signum() {
                changes += 1;
            }
            last = v;
        }
    }
    changes as f64 / ((u.len() - 1) as f64 * dt)
}

/// Fraction of the signal's power above `cutoff_hz` (Parseval over a zero-padded FFT of the
/// signal sampled every `dt`); 0 for a zero signal.
#[must_use]
pub fn power_fraction_above(u: &[f64], dt: f64, cutoff_hz: f64) -> f64 {
    PowerSpectrum::default().fraction_above(u, dt, cutoff_hz)
}

/// [`power_fraction_above`] for many series: the FFT's buffers and twiddle table are kept
/// between calls, and the table is rebuilt only when the padded length changes (the n/2
/// sin/cos of a 2¹⁹-point table cost as much as a third of the transform).
#[derive(Clone, Debug, Default)]
pub struct PowerSpectrum {
    n: usize,
    twiddles: Vec<(f64, f64)>,
    re: Vec<f64>,
    im: Vec<f64>,
    stage: Vec<(f64, f64)>,
}

impl PowerSpectrum {
    /// Fraction of the power of `u` (sampled every `dt`) above `cutoff_hz`; the same number
    /// as [`power_fraction_above`].
    pub fn fraction_above(&mut self, u: &[f64], dt: f64, cutoff_hz: f64) -> f64 {
        if u.len() < 2 || !(dt > 0.0) {
            // One sample has only the DC bin, which is never above a cutoff.
            return 0.0;
        }
        let n = u.len().next_power_of_two();
        let df = 1.0 / (n as f64 * dt);
        let (mut above, mut total) = (0.0, 0.0);
        self.power(u, n, |k, p| {
            // Bins k and n − k are the same |frequency|: `p` counts both.
            total += p;
            if k as f64 * df > cutoff_hz {
                above += p;
            }
        });
        if total > 0.0 { above / total } else { 0.0 }
    }

    /// The power spectrum |X_k|² of `u` zero-padded to `n` (a power of two, ≥ 2), for
    /// k = 0..=n/2, each passed to `bin(k, p)` with p = |X_k|² + |X_{n−k}|² (one term for k = 0
    /// and n/2).
    ///
    /// A real signal's spectrum from one complex FFT of half the length: z_m = u_{2m} +
    /// i u_{2m+1}, Z = FFT_{n/2}(z), then X_k = E_k + W_n^k O_k with E_k = (Z_k + Z̄_{n/2−k})/2
    /// and O_k = (Z_k − Z̄_{n/2−k})/(2i). Half the butterflies and half the memory of the padded
    /// complex transform, and one table of n/2 twiddles serves every stage.
    fn power(&mut self, u: &[f64], n: usize, mut bin: impl FnMut(usize, f64)) {
        if self.n != n {
            self.n = n;
            self.twiddles = twiddle_table(n);
        }
        let half = n / 2;
        let sample = |i: usize| u.get(i).copied().unwrap_or(0.0);
        self.re.clear();
        self.re.extend((0..half).map(|m| sample(2 * m)));
        self.im.clear();
        self.im.extend((0..half).map(|m| sample(2 * m + 1)));
        fft_with(
            &mut self.re,
            &mut self.im,
            &self.twiddles,
            2,
            &mut self.stage,
        );
        let (re, im) = (&self.re, &self.im);
        for k in 0..=half {
            let (zr, zi) = (re[k % half], im[k % half]);
            let (cr, ci) = (re[(half - k) % half], -im[(half - k) % half]);
            let (er, ei) = (0.5 * (zr + cr), 0.5 * (zi + ci));
            // (Z − conj)/(2i) = (−i/2)(Z − conj).
            let (or, oi) = (0.5 * (zi - ci), -0.5 * (zr - cr));
            let (s, c) = if k < half {
                self.twiddles[k]
            } else {
                (0.0, -1.0)
            };
            let (xr, xi) = (er + c * or - s * oi, ei + c * oi + s * or);
            let p = xr * xr + xi * xi;
            bin(k, if k == 0 || k == half { p } else { 2.0 * p });
        }
    }
}

/// (sin, cos) of −2πk/n for k < n/2: the twiddles of an n-point FFT's last stage. A stage of
/// length `len` uses every (n/len)-th: −2π/len·k and −2π/n·(k·n/len) differ by a power-of-two
/// scaling, so they are the same numbers.
fn twiddle_table(n: usize) -> Vec<(f64, f64)> {
    let angle = -2.0 * std::f64::consts::PI / n as f64;
    (0..n / 2).map(|k| (angle * k as f64).sin_cos()).collect()
}

/// In-place iterative radix-2 FFT (length a power of two).
#[cfg(test)]
fn fft(re: &mut [f64], im: &mut [f64]) {
    let twiddles = twiddle_table(re.len().max(2));
    fft_with(re, im, &twiddles, 1, &mut Vec::new());
}

/// [`fft`] with the twiddles of an FFT `stride` times longer (`twiddle_table(stride · n)`);
/// `stage` is scratch.
fn fft_with(
    re: &mut [f64],
    im: &mut [f64],
    twiddles: &[(f64, f64)],
    stride: usize,
    stage: &mut Vec<(f64, f64)>,
) {
    let n = re.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    // Each stage's twiddles copied out contiguous: read with a stride inside the butterflies,
    // the table's cache misses were a fifth of the transform.
    let mut len = 2;
    while len <= n {
        let step = stride * n / len;
        stage.clear();
        stage.extend(twiddles.iter().step_by(step).take(len / 2));
        for start in (0..n).step_by(len) {
            for (k, &(s, c)) in stage.iter().enumerate() {
                let (a, b) = (start + k, start + k + len / 2);
                let (tr, ti) = (re[b] * c - im[b] * s, re[b] * s + im[b] * c);
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
            }
        }
        len <<= 1;
    }
}

/// How much of a series' total variation falls near a train of events at t = k·spacing,
/// k ≥ 1 (e.g. the reversals of a periodic reference): (the share of Σ|u_{i+1} − u_i| whose
/// first sample lies within ±`window` of an event, the share of time those windows cover).
/// A chattering controller spreads its variation evenly (share ≈ time share); one that
/// "strongly adjusts" at the events concentrates it there.
#[must_use]
pub fn variation_near_events(u: &[f64], dt: f64, spacing: f64, window: f64) -> (f64, f64) {
    let near = |t: f64| {
        let k = (t / spacing).round();
        k >= 1.0 && (t - k * spacing).abs() <= window
    };
    let (mut inside, mut total, mut time_inside) = (0.0, 0.0, 0usize);
    for (k, w) in u.windows(2).enumerate() {
        let d = (w[1] - w[0]).abs();
        total += d;
        if near(k as f64 * dt) {
            inside += d;
            time_inside += 1;
        }
    }
    let share = if total > 0.0 { inside / total } else { 0.0 };
    (share, time_inside as f64 / u.len().max(1) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rms_and_cycles_of_a_sine() {
        let dt = 1e-3;
        let x: Vec<f64> = (0..2000)
            .map(|k| (2.0 * std::f64::consts::PI * k as f64 * dt).sin())
            .collect();
        assert!((rms(&x) - 0.5_f64.sqrt()).abs() < 1e-12);
        let cycles = per_cycle_rms(&x, 1000);
        assert_eq!(cycles.len(), 2);
        assert!(cycles.iter().all(|c| (c - 0.5_f64.sqrt()).abs() < 1e-12));
        // TV of one period of sin is 4 per second at 1 Hz.
        assert!((total_variation_rate(&x, dt) - 4.0).abs() < 1e-2);
        // Two zero crossings per period (k = 500, 1000, 1500 in 2 s, with the exact zeros
        // skipped) ⇒ 1.5 per second over 1.999 s.
        assert!((sign_changes_per_second(&x, dt) - 3.0 / 1.999).abs() < 1e-9);
    }

    #[test]
    fn fft_equals_the_direct_dft() {
        let n = 64;
        let x: Vec<f64> = (0..n).map(|k| ((k * 37 % 11) as f64 - 5.0) * 0.3).collect();
        let (mut re, mut im) = (x.clone(), vec![0.0; n]);
        fft(&mut re, &mut im);
        for f in 0..n {
            let (mut dr, mut di) = (0.0, 0.0);
            for (k, v) in x.iter().enumerate() {
                let a = -2.0 * std::f64::consts::PI * (f * k) as f64 / n as f64;
                dr += v * a.cos();
                di += v * a.sin();
            }
            assert!(
                (re[f] - dr).abs() < 1e-12 && (im[f] - di).abs() < 1e-12,
                "bin {f}"
            );
        }
    }

    /// The real-input spectrum equals the direct DFT's |X_k|² + |X_{n−k}|², padding included.
    #[test]
    fn real_fft_power_equals_the_direct_dft() {
        for len in [2usize, 3, 8, 50, 64] {
            let n = len.next_power_of_two();
            let x: Vec<f64> = (0..len)
                .map(|k| ((k * 37 % 11) as f64 - 5.0) * 0.3)
                .collect();
            let direct = |f: usize| {
                let (mut dr, mut di) = (0.0, 0.0);
                for (k, v) in x.iter().enumerate() {
                    let a = -2.0 * std::f64::consts::PI * (f * k) as f64 / n as f64;
                    dr += v * a.cos();
                    di += v * a.sin();
                }
                dr * dr + di * di
            };
            let mut seen = 0;
            PowerSpectrum::default().power(&x, n, |k, p| {
                let expected = if k == 0 || k == n / 2 {
                    direct(k)
                } else {
                    direct(k) + direct(n - k)
                };
                assert!(
                    (p - expected).abs() < 1e-10 * expected.max(1.0),
                    "len {len}, bin {k}: {p} vs {expected}"
                );
                seen += 1;
            });
            assert_eq!(seen, n / 2 + 1);
        }
    }

    #[test]
    fn power_fraction_separates_frequencies() {
        let dt = 1e-4;
        let n = 1 << 14;
        let t = |k: usize| k as f64 * dt;
        let low: Vec<f64> = (0..n)
            .map(|k| (2.0 * std::f64::consts::PI * 5.0 * t(k)).sin())
            .collect();
        let high: Vec<f64> = (0..n)
            .map(|k| (2.0 * std::f64::consts::PI * 500.0 * t(k)).sin())
            .collect();
        let mix: Vec<f64> = low.iter().zip(&high).map(|(a, b)| a + b).collect();
        assert!(power_fraction_above(&low, dt, 50.0) < 0.01);
        assert!(power_fraction_above(&high, dt, 50.0) > 0.99);
        let f = power_fraction_above(&mix, dt, 50.0);
        assert!((f - 0.5).abs() < 0.02, "{f}");
        // Parseval: the FFT preserves energy.
        let mut re = mix.clone();
        let mut im = vec![0.0; n];
        fft(&mut re, &mut im);
        let e_time: f64 = mix.iter().map(|v| v * v).sum();
        let e_freq: f64 = re.iter().zip(&im).map(|(a, b)| a * a + b * b).sum::<f64>() / n as f64;
        assert!((e_time - e_freq).abs() < 1e-9 * e_time);
    }
}
