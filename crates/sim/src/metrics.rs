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
    if u.is_empty() || !(dt > 0.0) {
        return 0.0;
    }
    let n = u.len().next_power_of_two();
    let mut re: Vec<f64> = u
        .iter()
        .copied()
        .chain(std::iter::repeat(0.0))
        .take(n)
        .collect();
    let mut im = vec![0.0; n];
    fft(&mut re, &mut im);
    let df = 1.0 / (n as f64 * dt);
    let (mut above, mut total) = (0.0, 0.0);
    for k in 0..n {
        // Bin k and bin n − k are the same |frequency|.
        let f = k.min(n - k) as f64 * df;
        let p = re[k] * re[k] + im[k] * im[k];
        total += p;
        if f > cutoff_hz {
            above += p;
        }
    }
    if total > 0.0 { above / total } else { 0.0 }
}

/// In-place iterative radix-2 FFT (length a power of two).
fn fft(re: &mut [f64], im: &mut [f64]) {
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
    // The twiddles of each stage once (the same expression as per butterfly, so the same
    // bits): n sin/cos in all instead of n/2 · log₂ n.
    let mut twiddles: Vec<(f64, f64)> = Vec::with_capacity(n / 2);
    let mut len = 2;
    while len <= n {
        let angle = -2.0 * std::f64::consts::PI / len as f64;
        twiddles.clear();
        twiddles.extend((0..len / 2).map(|k| (angle * k as f64).sin_cos()));
        for start in (0..n).step_by(len) {
            for (k, &(s, c)) in twiddles.iter().enumerate() {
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
