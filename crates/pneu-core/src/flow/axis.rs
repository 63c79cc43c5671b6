//! The interval of a table axis that holds a value: the lookup behind the flow table's
//! bracketing (\[Abry16\] Sec. III-C, Fig. 4).
//!
//! On a (nearly) uniform axis, such as the default table's 1-7 bar by 0.5 bar and 0-10 V by
//! 0.5 V, the interval is guessed by arithmetic, `floor((x - first)/step)`, and corrected by a
//! comparison with its neighbours: no search, and no chain of dependent loads. On any other
//! axis it is found by bisection. Both give the same interval for every value, so a table's
//! results do not depend on which was used: the arithmetic only chooses where the answer is
//! looked for.
//!
//! The guess is made with the `std` feature (a host: the simulator, the Python module) and not
//! without it (a microcontroller), where it does not pay. Measured with `firmware/run` against
//! the bisection alone: on the Cortex-M4F the servo step took 1.2 % fewer instructions; on the
//! soft-float Cortex-M3 and M0, which convert the guess to an index in software, 1.5 % more.
//! And the C interface grew by 296 B of flash, past its 16 KiB budget. On a host the
//! inverse is 1.37× faster (`cargo bench -p pneu-benches --bench controller`).

use crate::Real;

/// How far (in steps) a node may sit from its place on the uniform grid for the guess to be
/// used: with 1/4 step, the guess is the interval or one of its two neighbours.
const UNIFORM_TOLERANCE: f64 = 0.25;

/// The lookup of one strictly increasing axis of at least two points (it always bisects
/// without the `std` feature).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AxisIndex<T> {
    /// The axis's first node.
    first: T,
    /// Nodes per unit of the axis, `(n - 1)/(last - first)`; zero when the axis is not uniform
    /// enough to guess on (then the lookup bisects).
    per_unit: T,
}

impl<T: Real> AxisIndex<T> {
    /// The lookup of `axis` (strictly increasing, checked by the table's constructor).
    pub(crate) fn new(axis: &[T]) -> Self {
        let bisect = AxisIndex { first: T::ZERO, per_unit: T::ZERO };
        if !cfg!(feature = "std") {
            return bisect;
        }
        let [first, .., last] = *axis else { return bisect };
        let n1 = T::from_f64((axis.len() - 1) as f64);
        let step = (last - first) / n1;
        let tol = T::from_f64(UNIFORM_TOLERANCE) * step;
        let mut k = T::ZERO;
        let mut uniform = step > T::ZERO && step.is_finite();
        for &a in axis {
            uniform &= (a - (first + k * step)).abs() <= tol;
            k += T::ONE;
        }
        AxisIndex { first, per_unit: if uniform { n1 / (last - first) } else { T::ZERO } }
    }

    /// The largest `i <= n - 2` with `axis[i] <= x`, for `x` in `[first, last]` (`axis` the
    /// axis this lookup was made from): the interval `[axis[i], axis[i + 1]]` that holds `x`.
    #[inline]
    pub(crate) fn interval(&self, axis: &[T], x: T) -> usize {
        let n = axis.len();
        if n < 2 {
            return 0;
        }
        if !(cfg!(feature = "std") && self.per_unit > T::ZERO) {
            return axis.partition_point(|&a| a <= x).clamp(1, n - 1) - 1;
        }
        let mut i = ((x - self.first) * self.per_unit).floor_index().min(n - 2);
        // on an axis within the tolerance each loop turns at most once
        while i < n - 2 && at(axis, i + 1) <= x {
            i += 1;
        }
        while i > 0 && at(axis, i) > x {
            i -= 1;
        }
        i
    }
}

/// `s[k]`, or the largest float past its end (never for the indices above, and it would stop
/// both loops); keeps panic paths out of a firmware's image.
#[inline(always)]
fn at<T: Real>(s: &[T], k: usize) -> T {
    let max = T::MAX;
    *s.get(k).unwrap_or(&max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bisect(axis: &[f64], x: f64) -> usize {
        axis.partition_point(|&a| a <= x).clamp(1, axis.len() - 1) - 1
    }

    #[test]
    fn the_guess_finds_the_bisections_interval_on_every_axis() {
        let uniform: Vec<f64> = (0..13).map(|i| 1e5 + 0.5e5 * i as f64).collect();
        // nodes up to 0.2 step off the grid (a measured axis): still guessed
        let near: Vec<f64> = (0..13).map(|i| 1e5 + 0.5e5 * i as f64 + [0.0, 0.2e5, -0.1e5][i % 3] * 0.5).collect();
        let far = [1e5, 1.1e5, 1.2e5, 4e5, 7e5];
        for (axis, guessed) in [(&uniform[..], true), (&near[..], true), (&far[..], false), (&[0.0, 10.0][..], true)] {
            let idx = AxisIndex::new(axis);
            assert_eq!(idx.per_unit > 0.0, guessed && cfg!(feature = "std"), "{axis:?}");
            let (lo, hi) = (axis[0], axis[axis.len() - 1]);
            for k in 0..=20_000 {
                let x = lo + (hi - lo) * k as f64 / 20_000.0;
                assert_eq!(idx.interval(axis, x), bisect(axis, x), "x = {x}");
            }
            // every node and its neighbouring floats
            for &a in axis {
                for x in [a, a.next_up(), a.next_down()] {
                    let x = x.clamp(lo, hi);
                    assert_eq!(idx.interval(axis, x), bisect(axis, x), "x = {x}");
                }
            }
        }
    }

    #[test]
    fn the_same_in_f32() {
        let axis: Vec<f32> = (0..21).map(|j| 0.5 * j as f32).collect();
        let idx = AxisIndex::new(&axis);
        assert_eq!(idx.per_unit > 0.0, cfg!(feature = "std"));
        for k in 0..=100_000 {
            let x = 10.0 * k as f32 / 100_000.0;
            let b = axis.partition_point(|&a| a <= x).clamp(1, axis.len() - 1) - 1;
            assert_eq!(idx.interval(&axis, x), b, "x = {x}");
        }
    }
}
