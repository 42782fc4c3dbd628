//! Fixed-step classical Runge–Kutta integration (docs/model.md §15).

/// Which of the four RK4 stages a derivative is asked for: the stages are
/// at the step's start, twice at its middle and at its end.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// k1, at t.
    Start,
    /// k2 and k3, at t + h/2.
    Middle,
    /// k4, at t + h.
    End,
}

impl Stage {
    /// The stage's time in the step from `t` over `h`.
    #[inline]
    pub fn time(self, t: f64, h: f64) -> f64 {
        match self {
            Stage::Start => t,
            Stage::Middle => t + 0.5 * h,
            Stage::End => t + h,
        }
    }
}

/// One classical fourth-order Runge–Kutta step of ẋ = f(t, x) from `t`
/// over `h` (the stage times are [`Stage::time`]).
#[inline]
pub fn rk4_step<const N: usize>(
    mut f: impl FnMut(f64, &[f64; N]) -> [f64; N],
    t: f64,
    x: &[f64; N],
    h: f64,
) -> [f64; N] {
    rk4_stages(|stage, x| f(stage.time(t, h), x), x, h)
}

/// [`rk4_step`] with `f` told which stage it evaluates instead of its
/// time, so that a caller can supply time-dependent inputs by stage (the
/// plant's disturbance on its grid of stage times) rather than by
/// comparing times.
#[inline]
pub fn rk4_stages<const N: usize>(
    mut f: impl FnMut(Stage, &[f64; N]) -> [f64; N],
    x: &[f64; N],
    h: f64,
) -> [f64; N] {
    let axpy = |a: f64, d: &[f64; N]| -> [f64; N] { core::array::from_fn(|i| x[i] + a * d[i]) };
    let k1 = f(Stage::Start, x);
    let k2 = f(Stage::Middle, &axpy(0.5 * h, &k1));
    let k3 = f(Stage::Middle, &axpy(0.5 * h, &k2));
    let k4 = f(Stage::End, &axpy(h, &k3));
    core::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_is_fourth_order_on_exponential_decay() {
        let err = |h: f64| {
            let n = (1.0 / h).round() as usize;
            let mut x = [1.0];
            for k in 0..n {
                x = rk4_step(|_, x: &[f64; 1]| [-x[0]], k as f64 * h, &x, h);
            }
            (x[0] - (-1.0f64).exp()).abs()
        };
        let ratio = err(0.1) / err(0.05);
        assert!((ratio - 16.0).abs() < 1.0, "error ratio {ratio}");
    }

    #[test]
    fn rk4_evaluates_time_varying_input_at_stage_times() {
        // ẋ = cos t integrates exactly enough to sin t.
        let mut x = [0.0];
        let h = 0.01;
        for k in 0..300 {
            x = rk4_step(|t, _: &[f64; 1]| [t.cos()], k as f64 * h, &x, h);
        }
        assert!((x[0] - 3.0f64.sin()).abs() < 1e-10);
    }
}
