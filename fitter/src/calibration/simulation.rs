//! Simulated measurements: the nominal model commands, a truth model with injected
//! errors moves, the set-up with its own errors and noise reads.

use super::backlash::{approach_directions, output_positions};
use super::setup::{MeasureError, Setup};
use super::{CalibrationError, GeometricErrors};
use crate::nominal::Nominal;
use flexfit_kinematics::Pose;
use rand::RngExt;
use rand_distr::StandardNormal;

/// One measurement: the set-points sent and what the PSDs read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// The commanded pose.
    pub commanded: Pose,
    /// Actuator set-points (encoder readings), m.
    pub setpoints: [f64; 6],
    /// PSD readings [x1, y1, x2, y2], m.
    pub readings: [f64; 4],
    /// PSD 3's readings [y3, z3] (m) of the six-DOF set-up, if it was used.
    pub readings3: Option<[f64; 2]>,
}

impl Measurement {
    /// The readings as [`Setup::all_readings`] lays them out (y3, z3 zero if absent).
    pub fn all_readings(&self) -> [f64; 6] {
        let r = self.readings;
        let r3 = self.readings3.unwrap_or([0.0; 2]);
        [r[0], r[1], r[2], r[3], r3[0], r3[1]]
    }
}

/// Noise of a simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    /// Seed of the Gaussian generator.
    pub seed: u64,
    /// Multiplies the set-up's PSD noise; encoders are quantised when > 0.
    pub scale: f64,
}

/// The paper trajectory (section 4.4): the four corners (±`half`, ±`half`) of the task
/// space, at each the neutral orientation and ±`angle` about x and about y (20 poses).
pub fn paper_trajectory(half: f64, angle: f64) -> Vec<Pose> {
    let mut out = Vec::with_capacity(20);
    for (sx, sy) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
        let (x, y) = (sx * half, sy * half);
        for (a, b) in [
            (0.0, 0.0),
            (angle, 0.0),
            (-angle, 0.0),
            (0.0, angle),
            (0.0, -angle),
        ] {
            out.push(Pose::new(x, y, 0.0, a, b, 0.0));
        }
    }
    out
}

pub(crate) fn kin_err(row: usize, what: &str, e: impl std::fmt::Display) -> CalibrationError {
    CalibrationError::Kinematics {
        row,
        what: what.to_string(),
        message: e.to_string(),
    }
}

/// Simulated measurements: set-points from `nominal`'s inverse of each commanded pose
/// (of its held pose when `nominal` has a free mirror), the attained pose from `truth`
/// at those set-points (e.g. the forward kinematics of a model with injected errors),
/// readings from `setup` with `errors`' set-up errors plus Gaussian noise. The poses
/// are visited in their order, so the actuators' lost motion (`errors.backlash`) moves
/// the outputs by −b_i or +b_i by the direction each arm last moved
/// ([`approach_directions`] of the commanded set-points). A reading
/// off its PSD, noise-free or noisy, is an error naming the pose: a real PSD does not
/// report it. With noise on, the recorded set-points
/// are the encoder readings: the commanded ones quantised to the encoder resolution.
/// With a third sensor in `setup` PSD 3's readings are recorded too; its noise comes
/// from a second generator (seed `seed` XOR a constant), so that x1 … y2 are the same as
/// the two-PSD simulation's with the same seed.
pub fn simulate(
    nominal: &Nominal,
    truth: &dyn Fn(&[f64; 6]) -> Result<Pose, String>,
    setup: &Setup,
    errors: &GeometricErrors,
    poses: &[Pose],
    noise: Option<Noise>,
) -> Result<Vec<Measurement>, CalibrationError> {
    let true_setup = errors.apply_setup(setup);
    let mut rng = noise.map(|n| crate::random::seeded(n.seed));
    let mut rng3 = noise.map(|n| crate::random::seeded(n.seed ^ 0x5053_4433_5053_4433));
    let scale = noise.map_or(0.0, |n| n.scale);
    let mut out = Vec::with_capacity(poses.len());
    let mut setpoints = Vec::with_capacity(poses.len());
    for (i, pose) in poses.iter().enumerate() {
        let row = i + 1;
        setpoints.push(
            nominal
                .inverse(pose)
                .map_err(|e| kin_err(row, "nominal inverse kinematics", e))?,
        );
    }
    // the rows are the order of the moves: each arm's lost motion follows its direction
    let directions = approach_directions(&setpoints);
    for (i, (pose, q)) in poses.iter().zip(setpoints).enumerate() {
        let row = i + 1;
        // The actuators reach the commanded set-points; their encoders report them
        // quantised, which is what the measurement records (a uniform error of ±res/2).
        let mut recorded = q;
        if scale > 0.0 && setup.encoder_resolution > 0.0 {
            for v in &mut recorded {
                *v = (*v / setup.encoder_resolution).round() * setup.encoder_resolution;
            }
        }
        let output = output_positions(&q, &directions[i], &errors.backlash);
        let attained = truth(&output).map_err(|e| kin_err(row, "true forward kinematics", e))?;
        let mut readings = true_setup
            .readings(&attained)
            .map_err(|source| CalibrationError::Measure { row, source })?;
        if let Some(rng) = rng.as_mut() {
            for (k, r) in readings.iter_mut().enumerate() {
                *r += scale * setup.noise[k / 2] * rng.sample::<f64, _>(StandardNormal);
            }
            on_sensor(row, 1, [readings[0], readings[1]], setup.half_size)?;
            on_sensor(row, 2, [readings[2], readings[3]], setup.half_size)?;
        }
        let readings3 = match true_setup.third {
            Some(t) => {
                let mut r3 = true_setup
                    .readings3(&attained)
                    .map_err(|source| CalibrationError::Measure { row, source })?;
                if let Some(rng) = rng3.as_mut() {
                    for r in &mut r3 {
                        *r += scale * t.noise * rng.sample::<f64, _>(StandardNormal);
                    }
                    on_sensor(row, 3, r3, t.half_size)?;
                }
                Some(r3)
            }
            None => None,
        };
        out.push(Measurement {
            commanded: *pose,
            setpoints: recorded,
            readings,
            readings3,
        });
    }
    Ok(out)
}

/// A noisy reading `reading` (m) of PSD `psd` is on its active area (±`half_size`, m):
/// the noise-free spot was, but the noise may carry it off, and a real sensor would not
/// report it.
fn on_sensor(
    row: usize,
    psd: u8,
    reading: [f64; 2],
    half_size: f64,
) -> Result<(), CalibrationError> {
    if reading.iter().all(|v| v.abs() <= half_size) {
        Ok(())
    } else {
        Err(CalibrationError::Measure {
            row,
            source: MeasureError::NoisyOffSensor {
                psd,
                reading,
                half_size,
            },
        })
    }
}
