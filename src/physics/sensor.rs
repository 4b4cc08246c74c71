//! The 6-axis force/torque sensor between link 6 and the eraser.
//!
//! It reads the wrench the pad exerts on the surfaces,
//! moments about the tool origin, tool axes: pressing reads +F along tool +y.
//! An optional model of a real sensor adds, in this order, a constant bias,
//! seeded Gaussian noise (ChaCha8 from `rand_chacha`, seeded
//! with `seed_from_u64`; standard normals from `rand_distr`, both pinned to
//! exact versions so a seed gives the same noise on every build) and a first-order low-pass filter:
//! `raw_k = true_k + bias + noise_k`, `y_k = y_{k-1} + a (raw_k - y_{k-1})`,
//! `a = 1 - exp(-2 pi f_c dt)` (the exact discretisation of
//! `tau y' + y = raw` with a zero-order hold, `tau = 1 / (2 pi f_c)`),
//! `y_0 = raw_0`. All three are off by default; the same seed gives the same
//! readings. The true wrench stays available in
//! [`super::contact::ContactState`] for the metrics.

use serde::{Deserialize, Serialize};

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

use crate::math::{Vec3, Wrench};
use crate::params::{ParamError, check_nonneg, check_vector};

/// The sensor model's parameters; the default is an ideal sensor.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorParams {
    /// Standard deviation of the noise on each force component (N).
    pub noise_force_std_n: f64,
    /// Standard deviation of the noise on each moment component (N m).
    pub noise_moment_std_n_m: f64,
    /// Constant force bias (N, tool axes).
    pub bias_force_n: [f64; 3],
    /// Constant moment bias (N m, tool axes).
    pub bias_moment_n_m: [f64; 3],
    /// Low-pass cut-off frequency f_c (Hz); 0 = no filter.
    pub lowpass_cutoff_hz: f64,
    /// Seed of the noise generator.
    pub seed: u64,
}

/// The sensor's state: its noise generator and filter memory.
#[derive(Debug, Clone)]
pub struct ForceTorqueSensor {
    params: SensorParams,
    bias: Wrench,
    rng: ChaCha8Rng,
    reading: Option<Wrench>,
}

impl ForceTorqueSensor {
    /// A sensor with validated `params` and no reading yet.
    pub fn new(params: &SensorParams) -> Result<Self, ParamError> {
        check_nonneg("contact.sensor.noise_force_std_n", params.noise_force_std_n)?;
        check_nonneg(
            "contact.sensor.noise_moment_std_n_m",
            params.noise_moment_std_n_m,
        )?;
        check_nonneg("contact.sensor.lowpass_cutoff_hz", params.lowpass_cutoff_hz)?;
        let bias = Wrench {
            force: check_vector("contact.sensor.bias_force_n", params.bias_force_n, false)?,
            moment: check_vector(
                "contact.sensor.bias_moment_n_m",
                params.bias_moment_n_m,
                false,
            )?,
        };
        Ok(Self {
            params: *params,
            bias,
            rng: ChaCha8Rng::seed_from_u64(params.seed),
            reading: None,
        })
    }

    /// Takes one sample of `true_tool` (the true wrench, tool axes, about the
    /// tool origin), `dt` (s) after the previous one, and returns the reading.
    pub fn sample(&mut self, true_tool: &Wrench, dt: f64) -> Wrench {
        let p = &self.params;
        let mut raw = Wrench {
            force: true_tool.force + self.bias.force,
            moment: true_tool.moment + self.bias.moment,
        };
        if p.noise_force_std_n > 0.0 || p.noise_moment_std_n_m > 0.0 {
            let rng = &mut self.rng;
            let mut normal = || -> f64 { StandardNormal.sample(rng) };
            raw.force += Vec3::from_fn(|_, _| normal()) * p.noise_force_std_n;
            raw.moment += Vec3::from_fn(|_, _| normal()) * p.noise_moment_std_n_m;
        }
        let reading = match self.reading {
            Some(prev) if p.lowpass_cutoff_hz > 0.0 => {
                let a = 1.0 - (-std::f64::consts::TAU * p.lowpass_cutoff_hz * dt).exp();
                Wrench {
                    force: prev.force + (raw.force - prev.force) * a,
                    moment: prev.moment + (raw.moment - prev.moment) * a,
                }
            }
            _ => raw,
        };
        self.reading = Some(reading);
        reading
    }

    /// The latest reading (zero before the first sample).
    pub fn reading(&self) -> Wrench {
        self.reading.unwrap_or_default()
    }
}
