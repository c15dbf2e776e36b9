//! Minimum-jerk segments joining goal locations (paper Sec. III, "1D Synthetic":
//! "a minimum jerk trajectory connecting all the locations").
//!
//! Each segment runs x0 + (x1 − x0)·p(s) with p(s) = 10s³ − 15s⁴ + 6s⁵, which has
//! zero velocity and acceleration at both ends, so a trajectory rests at every goal.

/// Position profile p(s) of a minimum-jerk move from 0 to 1, s in [0, 1].
pub fn profile(s: f64) -> f64 {
    s * s * s * (10.0 + s * (-15.0 + 6.0 * s))
}

/// dp/ds = 30 s² (1 − s)².
pub fn profile_velocity(s: f64) -> f64 {
    30.0 * s * s * (1.0 - s) * (1.0 - s)
}

/// d²p/ds² = 60 s (1 − s)(1 − 2s).
pub fn profile_acceleration(s: f64) -> f64 {
    60.0 * s * (1.0 - s) * (1.0 - 2.0 * s)
}

/// Knot times (n + 1 entries, in steps) of n segments with the given relative
/// durations, scaled so that the trajectory spans steps 0 ..= T − 1 exactly.
pub fn knot_times(durations: &[f64], steps: usize, out: &mut Vec<f64>) {
    let total: f64 = durations.iter().sum();
    let span = (steps - 1) as f64;
    out.clear();
    out.push(0.0);
    let mut acc = 0.0;
    for d in &durations[..durations.len() - 1] {
        acc += d;
        out.push(acc / total * span);
    }
    // The last knot is set, not summed, so rounding never moves the final goal off step T − 1.
    out.push(span);
}

/// Internal segment boundaries: the step nearest each knot between two segments
/// (n − 1 entries for n segments).
pub fn boundary_steps(knots: &[f64]) -> Vec<usize> {
    knots[1..knots.len() - 1]
        .iter()
        .map(|k| k.round() as usize)
        .collect()
}

/// Samples the minimum-jerk path through `goals` (n + 1 points of `dim` values,
/// flat) at integer steps, segment k spanning `knots[k] ..= knots[k + 1]`.
/// Writes `out[t * dim + d]` for t in 0 .. T, with T = `out.len() / dim`.
pub fn render(goals: &[f64], dim: usize, knots: &[f64], out: &mut [f64]) {
    let segments = knots.len() - 1;
    debug_assert_eq!(goals.len(), (segments + 1) * dim);
    let mut k = 0;
    for (t, row) in out.chunks_exact_mut(dim).enumerate() {
        let time = t as f64;
        while k + 1 < segments && time > knots[k + 1] {
            k += 1;
        }
        let s = ((time - knots[k]) / (knots[k + 1] - knots[k])).clamp(0.0, 1.0);
        let p = profile(s);
        let (from, to) = (
            &goals[k * dim..(k + 1) * dim],
            &goals[(k + 1) * dim..(k + 2) * dim],
        );
        for ((x, a), b) in row.iter_mut().zip(from).zip(to) {
            *x = a + (b - a) * p;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central finite differences of the profile, so the analytic derivatives are checked, not assumed.
    fn fd(f: impl Fn(f64) -> f64, s: f64, h: f64) -> f64 {
        (f(s + h) - f(s - h)) / (2.0 * h)
    }

    #[test]
    fn segment_hits_endpoints_at_rest() {
        assert_eq!(profile(0.0), 0.0);
        assert!((profile(1.0) - 1.0).abs() < 1e-15);
        for s in [0.0, 1.0] {
            assert!(profile_velocity(s).abs() < 1e-12, "velocity at s = {s}");
            assert!(
                profile_acceleration(s).abs() < 1e-12,
                "acceleration at s = {s}"
            );
        }
        // Extending p beyond [0, 1] by its end values, finite differences at the ends vanish too.
        let clamped = |s: f64| profile(s.clamp(0.0, 1.0));
        let h = 1e-4;
        for s in [0.0, 1.0] {
            assert!(fd(clamped, s, h).abs() < 1e-6, "fd velocity at s = {s}");
            let fd_acc = (clamped(s + h) - 2.0 * clamped(s) + clamped(s - h)) / (h * h);
            assert!(fd_acc.abs() < 1e-2, "fd acceleration at s = {s}: {fd_acc}");
        }
    }

    #[test]
    fn analytic_derivatives_match_finite_differences() {
        for i in 1..20 {
            let s = i as f64 / 20.0;
            assert!(
                (fd(profile, s, 1e-5) - profile_velocity(s)).abs() < 1e-6,
                "velocity at {s}"
            );
            assert!(
                (fd(profile_velocity, s, 1e-5) - profile_acceleration(s)).abs() < 1e-5,
                "acceleration at {s}"
            );
        }
    }

    #[test]
    fn rendered_path_visits_every_goal_and_rests_there() {
        let goals = [0.0, 1.0, -1.0, 0.5]; // 1-D, three segments
        let mut knots = Vec::new();
        knot_times(&[1.0, 0.7, 1.3], 101, &mut knots);
        for (k, want) in knots
            .iter()
            .zip([0.0, 100.0 / 3.0, 100.0 * 1.7 / 3.0, 100.0])
        {
            assert!((k - want).abs() < 1e-12, "knot {k}, want {want}");
        }
        assert_eq!(knots[3], 100.0, "the last knot must be exactly T - 1");
        let mut out = vec![0.0; 101];
        render(&goals, 1, &knots, &mut out);
        assert_eq!(out[0], 0.0);
        assert!((out[100] - 0.5).abs() < 1e-12);
        for (b, g) in boundary_steps(&knots).into_iter().zip([1.0, -1.0]) {
            // Within half a step of the knot the path is flat to O(s³).
            assert!(
                (out[b] - g).abs() < 1e-3,
                "goal {g} at step {b}: {}",
                out[b]
            );
            assert!(
                (out[b + 1] - out[b - 1]).abs() < 2e-2,
                "not at rest at step {b}"
            );
        }
    }
}
