//! Fixed-step classical Runge-Kutta (RK4) into caller-owned buffers: no allocation per step.

/// A system `dx/dt = f(t, x)` with a state of `N` components.
pub trait System<const N: usize> {
    /// Writes `dx/dt` at time `t_s` and state `x` into `dx`.
    fn derivatives(&self, t_s: f64, x: &[f64; N], dx: &mut [f64; N]);
}

/// Advances `x` from `t_s` by one RK4 step of `h_s` seconds, in place.
///
/// ```
/// use pneu_sim::integrate::{System, rk4_step};
/// struct Decay;
/// impl System<1> for Decay {
///     fn derivatives(&self, _t: f64, x: &[f64; 1], dx: &mut [f64; 1]) { dx[0] = -x[0]; }
/// }
/// let mut x = [1.0];
/// for k in 0..100 { rk4_step(&Decay, k as f64 * 0.01, &mut x, 0.01); }
/// assert!((x[0] - (-1.0_f64).exp()).abs() < 1e-9);
/// ```
pub fn rk4_step<S: System<N>, const N: usize>(sys: &S, t_s: f64, x: &mut [f64; N], h_s: f64) {
    let mut k1 = [0.0; N];
    let mut k2 = [0.0; N];
    let mut k3 = [0.0; N];
    let mut k4 = [0.0; N];
    let mut tmp = [0.0; N];
    sys.derivatives(t_s, x, &mut k1);
    for i in 0..N {
        tmp[i] = x[i] + 0.5 * h_s * k1[i];
    }
    sys.derivatives(t_s + 0.5 * h_s, &tmp, &mut k2);
    for i in 0..N {
        tmp[i] = x[i] + 0.5 * h_s * k2[i];
    }
    sys.derivatives(t_s + 0.5 * h_s, &tmp, &mut k3);
    for i in 0..N {
        tmp[i] = x[i] + h_s * k3[i];
    }
    sys.derivatives(t_s + h_s, &tmp, &mut k4);
    for i in 0..N {
        x[i] += h_s / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Harmonic oscillator: x'' = -x, exact solution cos(t).
    struct Osc;
    impl System<2> for Osc {
        fn derivatives(&self, _t: f64, x: &[f64; 2], dx: &mut [f64; 2]) {
            dx[0] = x[1];
            dx[1] = -x[0];
        }
    }

    fn error_at(h: f64) -> f64 {
        let mut x = [1.0, 0.0];
        let n = (2.0 / h).round() as usize;
        for k in 0..n {
            rk4_step(&Osc, k as f64 * h, &mut x, h);
        }
        (x[0] - 2.0_f64.cos()).abs()
    }

    #[test]
    fn fourth_order_convergence() {
        // halving h divides the global error by 2^4 = 16 (within 10 %)
        let ratio = error_at(0.02) / error_at(0.01);
        assert!((ratio - 16.0).abs() < 1.6, "ratio {ratio}");
    }
}
