//! The finiteness check every entry point runs on its inputs.

/// The index of the first entry of `x` that is NaN or ±∞, if any.
///
/// Every hot-path entry point checks its inputs with this on every call, so the common
/// all-finite case is one branch-free pass (a bit test per lane, which LLVM vectorises); only a
/// failing vector is searched a second time for the index to report.
///
/// ```
/// assert_eq!(modex_lie::finite::first_non_finite(&[1.0, 2.0]), None);
/// assert_eq!(modex_lie::finite::first_non_finite(&[1.0, f64::NAN, f64::INFINITY]), Some(1));
/// ```
#[inline]
#[must_use]
pub fn first_non_finite(x: &[f64]) -> Option<usize> {
    // An OR over the exponent fields (all ones for NaN and ±∞) vectorises; a search does not.
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    let any = x.iter().fold(0u64, |acc, v| {
        acc | u64::from(v.to_bits() & EXPONENT == EXPONENT)
    });
    if any != 0 {
        x.iter().position(|v| !v.is_finite())
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::first_non_finite;

    #[test]
    fn finds_the_first_nan_or_infinity_at_any_position() {
        assert_eq!(first_non_finite(&[]), None);
        for n in [1, 7, 33] {
            let finite: Vec<f64> = (0..n)
                .map(|i| f64::MAX * (i as f64 - 3.0).signum())
                .collect();
            assert_eq!(first_non_finite(&finite), None);
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                for at in 0..n {
                    let mut x = finite.clone();
                    x[at] = bad;
                    if at + 1 < n {
                        x[n - 1] = f64::NAN;
                    }
                    assert_eq!(first_non_finite(&x), Some(at), "{bad} at {at} of {n}");
                }
            }
        }
    }
}
