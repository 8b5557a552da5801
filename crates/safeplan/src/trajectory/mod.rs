//! Trajectories: minimum-time, jerk-limited timing of a joint path (Sec. 6.1.1, eqs. 13-14).
//!
//! A [`Trajectory`] is a piecewise cubic in time per joint, Q(r) = b0 + b1 r + b2 r^2 + b3 r^3
//! (eq. 13), with position, velocity and acceleration continuous and the jerk constant on each
//! piece; the acceleration of every segment is a trapezoid. [`time_path`] builds one from a
//! path and the joint limits, scaled by the speed factor k of eq. 14.
//!
//! ```
//! use safeplan::trajectory::{time_path, KinematicLimits, TrajectorySettings, SPEED_FAST};
//! let limits = KinematicLimits { max_velocity: vec![1.0], max_acceleration: vec![2.0], max_jerk: vec![10.0] };
//! let traj = time_path(&[0.0, 1.0], 1, &limits, SPEED_FAST, &TrajectorySettings::default()).unwrap();
//! assert!((traj.duration() - (1.0 + 0.5 + 0.2)).abs() < 1e-12); // D/v + v/a + a/j
//! let slow = time_path(&[0.0, 1.0], 1, &limits, 0.5, &TrajectorySettings::default()).unwrap();
//! assert!((slow.duration() - 2.0 * traj.duration()).abs() < 1e-12); // r = k t
//! ```

pub mod profile;
pub mod segment;
pub mod settings;
mod time_path;

pub use settings::{
    check_speed, KinematicLimits, TrajectorySettings, DEFAULT_CONTROL_PERIOD, DEFAULT_TOLERANCE, SPEED_FAST,
    SPEED_MEDIUM, SPEED_SLOW,
};
pub use time_path::{time_path, time_path_scaled, COLLINEAR_TOLERANCE, LIMIT_SLACK, REPEAT_TOLERANCE};

use crate::error::{Error, Result};

/// Most samples one `Trajectory::sample` call returns (ours: 10^7 samples of a 7-joint arm's
/// q, qd, qdd and qddd take 2.3 GB; a finer grid is a mistaken `dt`, refused before allocating).
pub const MAX_SAMPLES: usize = 10_000_000;

/// A timed joint trajectory: piecewise cubic per joint (eq. 13), at rest at both ends.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Number of joints.
    pub dof: usize,
    /// Speed factor k of eq. 14 (1 reaches the limits; velocity scales by k, acceleration by
    /// k^2, jerk by k^3, duration by 1/k).
    pub speed: f64,
    /// The limits the trajectory respects at k = 1.
    pub limits: KinematicLimits,
    /// The settings it was built with.
    pub settings: TrajectorySettings,
    /// Start of each piece and the end [s]: pieces + 1 increasing times from 0.
    pub knots: Vec<f64>,
    /// b0..b3 of eq. 13 per piece and joint, row-major (piece, joint), in the piece's local
    /// time [rad, rad/s, rad/s^2, rad/s^3].
    pub coefficients: Vec<[f64; 4]>,
    /// The path points after repeated and collinear points were merged, row-major (M, dof)
    /// [rad]; the trajectory starts at the first and ends at the last.
    pub corners: Vec<f64>,
    /// Upper bound on the per-joint distance from any path point to the trajectory [rad].
    pub max_deviation: f64,
    /// Time spent building it [ns].
    pub nanoseconds: u64,
}

/// Samples of a trajectory, row-major (N, dof) per quantity.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Samples {
    /// Sample times [s].
    pub t: Vec<f64>,
    /// Positions [rad].
    pub q: Vec<f64>,
    /// Velocities [rad/s].
    pub qd: Vec<f64>,
    /// Accelerations [rad/s^2].
    pub qdd: Vec<f64>,
    /// Jerks [rad/s^3].
    pub qddd: Vec<f64>,
}

/// Per-joint extremes of a trajectory, computed exactly from its pieces.
#[derive(Debug, Clone, PartialEq)]
pub struct Peaks {
    /// Largest |qd| per joint [rad/s].
    pub velocity: Vec<f64>,
    /// Largest |qdd| per joint [rad/s^2].
    pub acceleration: Vec<f64>,
    /// Largest |qddd| per joint [rad/s^3].
    pub jerk: Vec<f64>,
}

impl Trajectory {
    /// Rebuilds a trajectory from its parts (e.g. read back from a file), validated.
    #[allow(clippy::too_many_arguments)]
    pub fn from_parts(
        dof: usize,
        speed: f64,
        limits: KinematicLimits,
        settings: TrajectorySettings,
        knots: Vec<f64>,
        coefficients: Vec<[f64; 4]>,
        corners: Vec<f64>,
        max_deviation: f64,
    ) -> Result<Trajectory> {
        limits.validate(dof)?;
        check_speed(speed)?;
        settings.validate()?;
        if knots.len() < 2
            || knots[0] != 0.0
            || knots.windows(2).any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        {
            return Err(Error::input(
                "knots",
                format!("{} values", knots.len()),
                "expected >= 2 increasing times from 0",
            ));
        }
        if coefficients.len() != (knots.len() - 1) * dof
            || coefficients.iter().flatten().any(|c| !c.is_finite())
        {
            return Err(Error::input(
                "coefficients",
                coefficients.len(),
                "expected (pieces, dof) finite cubics",
            ));
        }
        if corners.len() < 2 * dof || corners.len() % dof != 0 || corners.iter().any(|c| !c.is_finite()) {
            return Err(Error::input("corners", corners.len(), "expected (M >= 2, dof) finite points"));
        }
        Ok(Trajectory {
            dof,
            speed,
            limits,
            settings,
            knots,
            coefficients,
            corners,
            max_deviation,
            nanoseconds: 0,
        })
    }

    /// Total duration [s].
    pub fn duration(&self) -> f64 {
        self.knots.last().copied().unwrap_or(0.0)
    }

    /// Number of cubic pieces.
    pub fn pieces(&self) -> usize {
        self.knots.len().saturating_sub(1)
    }

    /// Writes q, qd, qdd, qddd at time `t` [s] into the four `dof`-long slices; before 0 and
    /// after the end the arm rests at the first and last corner.
    pub fn evaluate_into(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64], qddd: &mut [f64]) {
        let dof = self.dof;
        let rest = if t <= 0.0 {
            Some(&self.corners[..dof])
        } else if t >= self.duration() {
            Some(&self.corners[self.corners.len() - dof..])
        } else {
            None
        };
        if let Some(at) = rest {
            q.copy_from_slice(at);
            for out in [qd, qdd, qddd] {
                out.fill(0.0);
            }
            return;
        }
        let m = self.knots.partition_point(|k| *k <= t).clamp(1, self.pieces()) - 1;
        let r = t - self.knots[m];
        for j in 0..dof {
            let [b0, b1, b2, b3] = self.coefficients[m * dof + j];
            q[j] = b0 + r * (b1 + r * (b2 + r * b3));
            qd[j] = b1 + r * (2.0 * b2 + 3.0 * r * b3);
            qdd[j] = 2.0 * b2 + 6.0 * r * b3;
            qddd[j] = 6.0 * b3;
        }
    }

    /// The trajectory at each of `times` [s].
    pub fn evaluate(&self, times: &[f64]) -> Samples {
        let n = times.len() * self.dof;
        let mut s = Samples {
            t: times.to_vec(),
            q: vec![0.0; n],
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
            qddd: vec![0.0; n],
        };
        for (i, t) in times.iter().enumerate() {
            let r = i * self.dof..(i + 1) * self.dof;
            let (q, qd, qdd, qddd) =
                (&mut s.q[r.clone()], &mut s.qd[r.clone()], &mut s.qdd[r.clone()], &mut s.qddd[r]);
            self.evaluate_into(*t, q, qd, qdd, qddd);
        }
        s
    }

    /// Samples every `period` [s] (the settings' control period when `None`) from 0, with the
    /// end always the last sample.
    pub fn sample(&self, period: Option<f64>) -> Result<Samples> {
        Ok(self.evaluate(&self.sample_times(period)?))
    }

    /// The times [s] that `sample` evaluates: every `period` (the control period when `None`)
    /// from 0, with the end always the last; at most [`MAX_SAMPLES`] of them.
    pub fn sample_times(&self, period: Option<f64>) -> Result<Vec<f64>> {
        let dt = period.unwrap_or(self.settings.control_period);
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::input("dt", dt, "the sampling period must be positive and finite [s]"));
        }
        let end = self.duration();
        let steps = (end / dt).floor();
        if steps >= MAX_SAMPLES as f64 {
            return Err(Error::input(
                "dt",
                dt,
                format!("gives {steps:.3e} samples of a {end} s trajectory; at most {MAX_SAMPLES} (ours)"),
            ));
        }
        let mut times: Vec<f64> = (0..=steps as usize).map(|i| i as f64 * dt).collect();
        // The end, unless the last sample already is it up to rounding.
        if end - times[times.len() - 1] > 1e-9 * dt {
            times.push(end);
        }
        Ok(times)
    }

    /// Exact per-joint extremes of |qd|, |qdd| and |qddd|: per piece the jerk is constant, the
    /// acceleration linear and the velocity quadratic.
    pub fn peaks(&self) -> Peaks {
        let dof = self.dof;
        let mut p = Peaks { velocity: vec![0.0; dof], acceleration: vec![0.0; dof], jerk: vec![0.0; dof] };
        for (m, w) in self.knots.windows(2).enumerate() {
            let h = w[1] - w[0];
            for j in 0..dof {
                let [_, b1, b2, b3] = self.coefficients[m * dof + j];
                let v = |r: f64| b1 + r * (2.0 * b2 + 3.0 * r * b3);
                let mut vmax = v(0.0).abs().max(v(h).abs());
                if b3 != 0.0 {
                    let r = -b2 / (3.0 * b3);
                    if r > 0.0 && r < h {
                        vmax = vmax.max(v(r).abs());
                    }
                }
                p.velocity[j] = p.velocity[j].max(vmax);
                p.acceleration[j] =
                    p.acceleration[j].max((2.0 * b2).abs().max((2.0 * b2 + 6.0 * h * b3).abs()));
                p.jerk[j] = p.jerk[j].max((6.0 * b3).abs());
            }
        }
        p
    }
}
