//! Sensor imperfections: per measured state an additive white
//! Gaussian noise (σ), a constant bias and a delay of an integer number of
//! control periods. The controller and its observers see only the
//! measurement; metrics use the true state. Off by default.
//!
//! The measurement of sample k for state i is
//! `y_i[k] = x_i[k − d_i] + b_i + σ_i n_i[k]` (with `x[j] = x[0]` for j < 0),
//! `n_i[k]` standard normal from one ChaCha8 stream seeded by
//! `sensors.seed`, drawn in state order for the states with σ > 0, so a run
//! is reproducible bit for bit and another seed gives another noise
//! realisation.

use std::collections::VecDeque;

use auvtrack_core::State;
use auvtrack_core::key_table::KeyTable;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// One measured state's imperfections; `Default` is a perfect sensor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, KeyTable)]
#[serde(default, deny_unknown_fields)]
pub struct SensorSpec {
    /// Standard deviation of the white noise \[unit of the state\].
    pub sigma: f64,
    /// Constant bias of the measurement \[unit of the state\].
    pub bias: f64,
    /// Delay of the measurement \[control periods\].
    pub delay: u32,
}

impl SensorSpec {
    fn is_ideal(&self) -> bool {
        self.sigma == 0.0 && self.bias == 0.0 && self.delay == 0
    }
}

/// Sensors of the ten states and the noise seed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, KeyTable)]
#[serde(default, deny_unknown_fields)]
pub struct Sensors {
    /// Seed of the noise stream (ChaCha8) of the sensors.
    pub seed: u64,
    /// North position \[m\]
    pub x: SensorSpec,
    /// East position \[m\]
    pub y: SensorSpec,
    /// Depth \[m\]
    pub z: SensorSpec,
    /// Pitch \[rad\]
    pub theta: SensorSpec,
    /// Yaw \[rad\]
    pub psi: SensorSpec,
    /// Surge velocity \[m/s\]
    pub u: SensorSpec,
    /// Sway velocity \[m/s\]
    pub v: SensorSpec,
    /// Heave velocity \[m/s\]
    pub w: SensorSpec,
    /// Pitch rate \[rad/s\]
    pub q: SensorSpec,
    /// Yaw rate \[rad/s\]
    pub r: SensorSpec,
}

impl Sensors {
    /// The specs in state order ([`State::FIELDS`]).
    pub fn specs(&self) -> [SensorSpec; 10] {
        [
            self.x, self.y, self.z, self.theta, self.psi, self.u, self.v, self.w, self.q, self.r,
        ]
    }

    /// True when every sensor is perfect (the paper scenario).
    pub fn is_ideal(&self) -> bool {
        self.specs().iter().all(SensorSpec::is_ideal)
    }
}

/// The running measurement model (noise stream and delay line).
#[derive(Clone, Debug)]
pub struct SensorModel {
    specs: [SensorSpec; 10],
    rng: ChaCha8Rng,
    history: VecDeque<[f64; 10]>,
    depth: usize,
}

impl SensorModel {
    /// A model for the given sensors.
    pub fn new(sensors: &Sensors) -> Self {
        let specs = sensors.specs();
        let depth = specs.iter().map(|s| s.delay as usize).max().unwrap_or(0) + 1;
        Self {
            specs,
            rng: ChaCha8Rng::seed_from_u64(sensors.seed),
            history: VecDeque::with_capacity(depth),
            depth,
        }
    }

    /// The measurement of the true state of the current sample. Call once
    /// per sample, in order.
    pub fn measure(&mut self, truth: &State) -> State {
        if self.history.len() == self.depth {
            self.history.pop_back();
        }
        self.history.push_front(truth.to_array());
        let mut y = [0.0; 10];
        for (i, spec) in self.specs.iter().enumerate() {
            let lag = (spec.delay as usize).min(self.history.len() - 1);
            let delayed = self.history[lag][i];
            let noise = if spec.sigma > 0.0 {
                let n: f64 = StandardNormal.sample(&mut self.rng);
                spec.sigma * n
            } else {
                0.0
            };
            y[i] = delayed + spec.bias + noise;
        }
        State::from_array(y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(x: f64) -> State {
        State {
            x,
            ..State::default()
        }
    }

    #[test]
    fn perfect_sensors_return_the_truth() {
        let mut m = SensorModel::new(&Sensors::default());
        let s = State::paper_initial();
        assert_eq!(m.measure(&s), s);
    }

    #[test]
    fn delay_and_bias() {
        let sensors = Sensors {
            x: SensorSpec {
                delay: 2,
                bias: 0.5,
                sigma: 0.0,
            },
            ..Sensors::default()
        };
        let mut m = SensorModel::new(&sensors);
        let seen: Vec<f64> = (0..5).map(|k| m.measure(&state(k as f64)).x).collect();
        assert_eq!(seen, vec![0.5, 0.5, 0.5, 1.5, 2.5]);
    }

    #[test]
    fn noise_has_the_requested_spread_and_depends_on_the_seed() {
        let sensors = Sensors {
            seed: 7,
            u: SensorSpec {
                sigma: 0.2,
                ..SensorSpec::default()
            },
            ..Sensors::default()
        };
        let draw = |sensors: &Sensors| {
            let mut m = SensorModel::new(sensors);
            (0..20_000)
                .map(|_| m.measure(&State::default()).u)
                .collect::<Vec<f64>>()
        };
        let a = draw(&sensors);
        assert_eq!(a, draw(&sensors), "same seed, same noise");
        assert_ne!(a, draw(&Sensors { seed: 8, ..sensors }));
        let n = a.len() as f64;
        let mean = a.iter().sum::<f64>() / n;
        let sd = (a.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
        assert!(
            mean.abs() < 0.01 && (sd - 0.2).abs() < 0.005,
            "mean {mean}, sd {sd}"
        );
    }
}
