//! Axis ticks of the live plots: steps of 1, 2 or 5 × 10^k, chosen from the axis' length on
//! screen so that labels never crowd and never vanish.
//!
//! egui_plot's default grid spacer offers only powers of ten, and its axis hides a label whose
//! step is closer than 20 points on screen. On a plot 70–110 points tall that often left one
//! label or none: 0.01 m steps on a 0.04 m hip-height range land just under 20 points and the
//! next step, 0.1 m, has no multiple inside the range; late in a run the 4 kN force peaks widen
//! the F_y range the same way. Here the step is the smallest 1-2-5 step at least
//! [`MIN_LABEL_PX`] apart, auto-scaled ranges are rounded out to whole steps (so both ends carry
//! a label), and a zoomed-in range with fewer than two multiples takes the next finer step.

/// Least distance between two labelled ticks on the value axis, points (a label is ~14 high).
pub const MIN_LABEL_PX: f64 = 18.0;
/// Least distance between two labelled ticks on the time axis, points (labels are wider).
pub const MIN_TIME_LABEL_PX: f64 = 56.0;
/// Least distance at which a finer step may still carry labels (one text height).
const LEAST_PX: f64 = 13.0;

/// The 1-2-5 step nearest above `x` (x > 0).
pub fn nice_above(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let p = libm::pow(10.0, libm::floor(libm::log10(x)));
    for m in [1.0, 2.0, 5.0, 10.0] {
        let s = m * p;
        if s >= x * (1.0 - 1e-9) {
            return s;
        }
    }
    10.0 * p
}

/// The 1-2-5 step just below `step`.
pub fn finer(step: f64) -> f64 {
    let p = libm::pow(10.0, libm::floor(libm::log10(step) + 1e-9));
    let m = libm::round(step / p);
    if m >= 5.0 {
        2.0 * p
    } else if m >= 2.0 {
        p
    } else {
        0.5 * p
    }
}

/// The labelled step for an axis showing `lo … hi` over `px` points, ticks at least `min_px`
/// apart; a step with fewer than two multiples in range gives way to finer ones while they stay
/// [`LEAST_PX`] apart.
pub fn step_for(lo: f64, hi: f64, px: f64, min_px: f64) -> f64 {
    let span = (hi - lo).abs();
    if !(span.is_finite() && span > 0.0 && px > 0.0) {
        return 1.0;
    }
    let per_px = span / px;
    let mut step = nice_above(min_px * per_px);
    while count(lo, hi, step) < 2 {
        let f = finer(step);
        if f / per_px < LEAST_PX {
            break;
        }
        step = f;
    }
    step
}

/// How many multiples of `step` lie in `lo … hi`.
pub fn count(lo: f64, hi: f64, step: f64) -> usize {
    marks(lo, hi, step).count()
}

/// The multiples of `step` in `lo … hi`, ascending.
pub fn marks(lo: f64, hi: f64, step: f64) -> impl Iterator<Item = f64> {
    let (lo, hi) = (lo.min(hi), lo.max(hi));
    let valid = step.is_finite() && step > 0.0 && lo.is_finite() && hi.is_finite();
    let first = if valid {
        libm::ceil(lo / step - 1e-9) as i64
    } else {
        1
    };
    let last = if valid {
        libm::floor(hi / step + 1e-9) as i64
    } else {
        0
    };
    // At most a few hundred ticks: a step that small is a caller's mistake, not a plot.
    let last = last.min(first + 400);
    (first..=last).map(move |k| {
        let v = k as f64 * step;
        // -0 prints as "-0.0".
        if v == 0.0 {
            0.0
        } else {
            v
        }
    })
}

/// Decimals that tell ticks `step` apart.
pub fn decimals(step: f64) -> usize {
    if !(step.is_finite() && step > 0.0) {
        return 0;
    }
    (-libm::floor(libm::log10(step) + 1e-9)).max(0.0) as usize
}

/// A tick label.
pub fn label(v: f64, step: f64) -> String {
    format!("{:.*}", decimals(step), v)
}

/// Room left at each end of an auto-scaled axis, points: half a label, so the end labels of
/// plots stacked one above the other never touch.
pub const END_PAD_PX: f64 = 8.0;

/// An auto-scaled range for an axis `px` points long: the data's `lo … hi` widened to at least
/// `min_span` (around its middle), rounded out to whole labelled steps (the smallest 1-2-5 step
/// whose rounded range still spaces labels [`MIN_LABEL_PX`] apart), plus [`END_PAD_PX`] at each
/// end.
pub fn auto_range(lo: f64, hi: f64, min_span: f64, px: f64) -> (f64, f64) {
    let (mut lo, mut hi) = if lo.is_finite() && hi.is_finite() && lo <= hi {
        (lo, hi)
    } else {
        (-0.5 * min_span, 0.5 * min_span)
    };
    if hi - lo < min_span {
        let mid = 0.5 * (lo + hi);
        lo = mid - 0.5 * min_span;
        hi = mid + 0.5 * min_span;
    }
    let inner = (px - 2.0 * END_PAD_PX).max(px * 0.5).max(1.0);
    let mut step = nice_above(MIN_LABEL_PX * (hi - lo) / inner);
    let (a, b) = loop {
        let a = libm::floor(lo / step + 1e-9) * step;
        let b = libm::ceil(hi / step - 1e-9) * step;
        // Accept once labels are far enough apart, or when the range is down to two steps
        // (a short axis across zero can do no better).
        if step / (b - a) * inner >= MIN_LABEL_PX
            || (b - a) / step <= 2.0 + 1e-9
            || b <= a
            || b.is_nan()
        {
            break (a, b);
        }
        step = nice_above(step * 1.000001);
    };
    let pad = END_PAD_PX * (b - a) / inner;
    (a - pad, b + pad)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps_are_1_2_5() {
        assert_eq!(nice_above(0.013), 0.02);
        assert_eq!(nice_above(0.02), 0.02);
        assert_eq!(nice_above(0.021), 0.05);
        assert_eq!(nice_above(0.06), 0.1);
        assert_eq!(nice_above(340.0), 500.0);
        assert!((finer(0.05) - 0.02).abs() < 1e-15);
        assert!((finer(0.02) - 0.01).abs() < 1e-15);
        assert!((finer(0.01) - 0.005).abs() < 1e-15);
    }

    /// The cases that lost their labels with egui_plot's power-of-ten spacer: a 0.04 m hip
    /// range and a 0–4 kN force range on a plot 70 points tall, a ±2 mrad torso range, and the
    /// same ranges at every height from 44 to 300 points.
    #[test]
    fn every_short_axis_gets_at_least_two_spaced_labels() {
        for (lo, hi) in [
            (0.83, 0.87),
            (0.0, 4000.0),
            (-0.002, 0.001),
            (-0.0061, 0.0012),
            (-150.0, 150.0),
            (0.845, 0.845 + 1e-9),
            (-1.0e5, 2.5e5),
        ] {
            for px in (50..300).step_by(3) {
                let px = px as f64;
                let (a, b) = auto_range(lo, hi, 1e-6, px);
                assert!(
                    a <= lo && b >= hi,
                    "range {a} … {b} misses the data {lo} … {hi}"
                );
                // Rounding out never blows the range up more than a step or so on each side.
                assert!(
                    b - a <= 4.0 * (hi - lo).max(1e-6) + 1e-9 || px < 70.0,
                    "{lo} … {hi} over {px}: {a} … {b}"
                );
                let step = step_for(a, b, px, MIN_LABEL_PX);
                let n = count(a, b, step);
                assert!(n >= 2, "{lo} … {hi} over {px} pt: {n} labels (step {step})");
                let spacing = step / (b - a) * px;
                assert!(spacing >= LEAST_PX - 1e-9, "labels {spacing} pt apart");
                // Distinct labels.
                let labels: Vec<String> = marks(a, b, step).map(|v| label(v, step)).collect();
                let mut u = labels.clone();
                u.dedup();
                assert_eq!(u, labels, "repeated labels");
            }
        }
    }

    #[test]
    fn zoomed_in_ranges_take_finer_steps() {
        // 0.0031 … 0.0049 over 60 points: 0.002 steps fit none; 0.001 gives 0.004 only; 0.0005.
        let step = step_for(0.0031, 0.0049, 60.0, MIN_LABEL_PX);
        assert!(count(0.0031, 0.0049, step) >= 2, "step {step}");
    }

    #[test]
    fn labels_and_marks() {
        assert_eq!(label(0.845, 0.005), "0.845");
        assert_eq!(label(1500.0, 500.0), "1500");
        let m: Vec<f64> = marks(-0.002, 0.001, 0.001).collect();
        assert_eq!(m, vec![-0.002, -0.001, 0.0, 0.001]);
        assert_eq!(label(m[2], 0.001), "0.000");
    }

    #[test]
    fn a_flat_line_gets_the_minimum_span() {
        // A flat line gets the minimum span around it, not a zero-height axis.
        let (a, b) = auto_range(0.845, 0.845, 0.01, 80.0);
        assert!(b - a >= 0.01 && a < 0.845 && b > 0.845);
    }
}
