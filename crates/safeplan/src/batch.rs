//! Batched kinematics and inertia over N configurations, written into flat row-major buffers
//! (the layout numpy uses) with one scratch workspace, so the loop never allocates.

use crate::error::{Error, Result};
use crate::inertia::{inertia_measure, mass_properties};
use crate::kinematics::{forward_kinematics_into, Frames};
use crate::math::Pose;
use crate::robot::Robot;

/// Checks a flat (N, dof) buffer of configurations and returns N.
pub fn check_batch(robot: &Robot, q: &[f64]) -> Result<usize> {
    let dof = robot.dof();
    if q.len() % dof != 0 {
        return Err(Error::input(
            "q",
            format!("{} values", q.len()),
            format!("expected a multiple of dof = {dof}"),
        ));
    }
    let n = q.len() / dof;
    for (r, row) in q.chunks_exact(dof).enumerate() {
        if let Some((c, v)) = row.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::input(format!("q[{r}][{c}]"), v, "joint values must be finite"));
        }
    }
    Ok(n)
}

/// Writes `pose` as a row-major 4x4 homogeneous matrix into `out[..16]`.
pub fn write_pose(pose: &Pose, out: &mut [f64]) {
    for r in 0..3 {
        out[4 * r..4 * r + 3].copy_from_slice(&pose.rotation[r]);
        out[4 * r + 3] = pose.translation[r];
    }
    out[12..16].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
}

/// Frames of the base, every link and the tool, as (N, dof + 2, 4, 4) into `out`.
pub fn forward_kinematics_batch(robot: &Robot, q: &[f64], out: &mut [f64]) -> Result<()> {
    let n = check_batch(robot, q)?;
    let per = (robot.dof() + 2) * 16;
    if out.len() != n * per {
        return Err(Error::input("out", out.len(), format!("expected {}", n * per)));
    }
    let mut frames = Frames::new(robot);
    for (qi, o) in q.chunks_exact(robot.dof()).zip(out.chunks_exact_mut(per)) {
        forward_kinematics_into(robot, qi, &mut frames);
        for (k, pose) in frames.links.iter().chain(std::iter::once(&frames.tool)).enumerate() {
            write_pose(pose, &mut o[16 * k..16 * (k + 1)]);
        }
    }
    Ok(())
}

/// Output buffers of `mass_properties_batch`: (N, 3), (N, 3, 3) and (N,).
pub struct MassPropertiesOut<'a> {
    /// Robot CoM per configuration [m], (N, 3).
    pub com: &'a mut [f64],
    /// I_b per configuration [kg m^2], (N, 3, 3).
    pub base_inertia: &'a mut [f64],
    /// The robot's scalar inertia measure per configuration [kg m^2], (N,).
    pub measure: &'a mut [f64],
}

/// FK + CoM + I_b + the scalar inertia measure for every configuration of a (N, dof) batch.
pub fn mass_properties_batch(robot: &Robot, q: &[f64], out: MassPropertiesOut) -> Result<()> {
    let n = check_batch(robot, q)?;
    if out.com.len() != 3 * n || out.base_inertia.len() != 9 * n || out.measure.len() != n {
        return Err(Error::input("out", n, "buffers must be (N, 3), (N, 3, 3) and (N,)"));
    }
    let mut frames = Frames::new(robot);
    for (i, qi) in q.chunks_exact(robot.dof()).enumerate() {
        forward_kinematics_into(robot, qi, &mut frames);
        let mp = mass_properties(robot, &frames);
        out.com[3 * i..3 * i + 3].copy_from_slice(&mp.com);
        for r in 0..3 {
            out.base_inertia[9 * i + 3 * r..9 * i + 3 * r + 3].copy_from_slice(&mp.base_inertia[r]);
        }
        out.measure[i] = inertia_measure(robot, &frames, &mp.base_inertia);
    }
    Ok(())
}
