//! Reduced-order linear extended state observers, one per velocity channel
//! (docs/model.md §8; Huang & Xue 2014 reduced-order ESO with Gao's bandwidth
//! parameterisation).
//!
//! Each velocity ν_i is measured, so only the total disturbance D_i of
//! ν̇_i = f_i^n + b_i^n τ_i + D_i is estimated:
//! ż = −ω z − ω² ν − ω (f^n + b^n τ), D̂ = z + ω ν, which makes D̂ a
//! first-order low-pass of D with bandwidth ω.

/// One reduced-order linear ESO (docs/model.md §8), discretised with forward Euler.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rleso {
    /// Observer bandwidth ω \[rad/s\]; forward Euler needs ω h < 2.
    pub omega: f64,
    z: f64,
}

impl Rleso {
    /// An observer initialised for the velocity `nu0` so that D̂(0) = 0.
    pub fn new(omega: f64, nu0: f64) -> Self {
        Self {
            omega,
            z: -omega * nu0,
        }
    }

    /// D̂ = z + ω ν for the current measured velocity.
    #[inline]
    pub fn estimate(&self, nu: f64) -> f64 {
        self.z + self.omega * nu
    }

    /// z ← z + h(−ω z − ω² ν − ω (f^n + b^n τ)) with the sample's velocity `nu`
    /// and the model-explained acceleration `known = f^n + b^n τ`.
    #[inline]
    pub fn update(&mut self, h: f64, nu: f64, known: f64) {
        let w = self.omega;
        self.z += h * (-w * self.z - w * w * nu - w * known);
    }
}

/// The five observers for (u, v, w, q, r).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RlesoBank {
    /// Observers in channel order.
    pub channels: [Rleso; 5],
}

impl RlesoBank {
    /// Observers with bandwidths `omega`, initialised on the velocities `nu0`.
    pub fn new(omega: [f64; 5], nu0: &[f64; 5]) -> Self {
        Self {
            channels: core::array::from_fn(|i| Rleso::new(omega[i], nu0[i])),
        }
    }

    /// D̂ for every channel.
    #[inline]
    pub fn estimate(&self, nu: &[f64; 5]) -> [f64; 5] {
        core::array::from_fn(|i| self.channels[i].estimate(nu[i]))
    }

    /// Advance every observer with the sample's velocities, nominal drift and
    /// the input term b^n τ actually applied.
    #[inline]
    pub fn update(&mut self, h: f64, nu: &[f64; 5], drift: &[f64; 5], input: &[f64; 5]) {
        for (i, obs) in self.channels.iter_mut().enumerate() {
            obs.update(h, nu[i], drift[i] + input[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn estimation_error_decays_as_one_minus_h_omega_to_the_k() {
        // ν̇ = known + D with constant D, known = 0: the discrete estimate obeys
        // D̂[k+1] = D̂[k] + hω(D − D̂[k]) exactly, so D − D̂[k] = D (1 − hω)^k.
        let (omega, h, d) = (10.0, 0.01, 0.37);
        let mut nu = 0.2;
        let mut obs = Rleso::new(omega, nu);
        for k in 0..300 {
            let err = d - obs.estimate(nu);
            let expect = d * (1.0 - h * omega).powi(k);
            assert!((err - expect).abs() < 1e-12, "k={k}: {err} vs {expect}");
            obs.update(h, nu, 0.0);
            nu += h * d; // exact integration of ν̇ = D over the step
        }
    }

    #[test]
    fn bank_tracks_each_channel_independently() {
        let h = 0.01;
        let d = [0.1, -0.2, 0.05, 0.3, -0.4];
        let known = [1.0, -0.5, 0.0, 0.2, 0.1];
        let mut nu = [0.0; 5];
        let mut bank = RlesoBank::new([10.0, 5.0, 20.0, 10.0, 10.0], &nu);
        for _ in 0..2000 {
            bank.update(h, &nu, &known, &[0.0; 5]);
            for i in 0..5 {
                nu[i] += h * (known[i] + d[i]);
            }
        }
        let est = bank.estimate(&nu);
        for i in 0..5 {
            assert!(
                (est[i] - d[i]).abs() < 1e-12,
                "channel {i}: {} vs {}",
                est[i],
                d[i]
            );
        }
    }
}
