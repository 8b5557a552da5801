//! Seeded randomized tests of the trajectory generator. The number of random cases is a knob:
//! `SAFEPLAN_RANDOM_CASES` (default 150).

use safeplan::trajectory::profile::JointBounds;
use safeplan::trajectory::{time_path, time_path_scaled, KinematicLimits, Trajectory, TrajectorySettings};
use safeplan::Error;

mod common;
use common::Rng;

fn cases() -> usize {
    common::cases("SAFEPLAN_RANDOM_CASES", 150)
}

fn random_limits(rng: &mut Rng, dof: usize) -> KinematicLimits {
    KinematicLimits {
        max_velocity: (0..dof).map(|_| rng.uniform(0.5, 4.0)).collect(),
        max_acceleration: (0..dof).map(|_| rng.uniform(1.0, 15.0)).collect(),
        max_jerk: (0..dof).map(|_| rng.uniform(10.0, 200.0)).collect(),
    }
}

/// A few waypoints anywhere in [-2, 2] rad.
fn random_waypoints(rng: &mut Rng, dof: usize) -> Vec<f64> {
    let n = 2 + rng.below(5);
    (0..n * dof).map(|_| rng.uniform(-2.0, 2.0)).collect()
}

/// A planner-like path: a random walk on a 0.1 rad grid, in straight runs.
fn random_grid_path(rng: &mut Rng, dof: usize) -> Vec<f64> {
    let mut q = vec![0.0; dof];
    let mut path = q.clone();
    for _ in 0..2 + rng.below(6) {
        let step: Vec<f64> = (0..dof).map(|_| (rng.below(3) as f64 - 1.0) * 0.1).collect();
        for _ in 0..1 + rng.below(8) {
            for (x, s) in q.iter_mut().zip(&step) {
                *x += s;
            }
            path.extend_from_slice(&q);
        }
    }
    path
}

fn random_case(rng: &mut Rng) -> (Vec<f64>, usize, KinematicLimits, f64, TrajectorySettings) {
    let dof = 1 + rng.below(7);
    let limits = random_limits(rng, dof);
    let path = if rng.below(2) == 0 { random_waypoints(rng, dof) } else { random_grid_path(rng, dof) };
    let speed = [0.1, 0.5, 1.0, rng.uniform(0.05, 1.0)][rng.below(4)];
    let tolerance = [0.0, 0.02, 0.05, 0.2][rng.below(4)];
    (path, dof, limits, speed, TrajectorySettings { control_period: 0.01, tolerance })
}

#[test]
fn random_trajectories_never_exceed_the_scaled_limits() {
    let mut rng = Rng(1);
    for case in 0..cases() {
        let (path, dof, limits, k, settings) = random_case(&mut rng);
        let Ok(traj) = time_path(&path, dof, &limits, k, &settings) else { continue };
        let peaks = traj.peaks();
        let s = traj.sample(Some(0.003)).unwrap();
        for j in 0..dof {
            let slack = 1.0 + 1e-8;
            let (v, a, jk) = (
                limits.max_velocity[j] * k,
                limits.max_acceleration[j] * k * k,
                limits.max_jerk[j] * k.powi(3),
            );
            assert!(peaks.velocity[j] <= v * slack, "case {case} joint {j}: v {} > {v}", peaks.velocity[j]);
            assert!(
                peaks.acceleration[j] <= a * slack,
                "case {case} joint {j}: a {} > {a}",
                peaks.acceleration[j]
            );
            assert!(peaks.jerk[j] <= jk * slack, "case {case} joint {j}: jerk {} > {jk}", peaks.jerk[j]);
            for i in 0..s.t.len() {
                assert!(s.qd[i * dof + j].abs() <= v * slack && s.qdd[i * dof + j].abs() <= a * slack);
                assert!(s.qddd[i * dof + j].abs() <= jk * slack, "case {case}");
            }
        }
    }
}

#[test]
fn position_velocity_and_acceleration_are_continuous_at_every_knot() {
    let mut rng = Rng(2);
    for case in 0..cases() {
        let (path, dof, limits, k, settings) = random_case(&mut rng);
        let Ok(traj) = time_path(&path, dof, &limits, k, &settings) else { continue };
        for m in 1..traj.pieces() {
            let h = traj.knots[m] - traj.knots[m - 1];
            for j in 0..dof {
                let [b0, b1, b2, b3] = traj.coefficients[(m - 1) * dof + j];
                let left = [
                    b0 + h * (b1 + h * (b2 + h * b3)),
                    b1 + h * (2.0 * b2 + 3.0 * h * b3),
                    2.0 * b2 + 6.0 * h * b3,
                ];
                let [c0, c1, c2, _] = traj.coefficients[m * dof + j];
                let right = [c0, c1, 2.0 * c2];
                for (d, (l, r)) in left.iter().zip(right).enumerate() {
                    assert!(
                        (l - r).abs() < 1e-8,
                        "case {case} knot {m} joint {j} derivative {d}: {l} vs {r}"
                    );
                }
            }
        }
    }
}

#[test]
fn trajectories_rest_at_the_first_and_last_path_point() {
    let mut rng = Rng(3);
    for case in 0..cases() {
        let (path, dof, limits, k, settings) = random_case(&mut rng);
        let Ok(traj) = time_path(&path, dof, &limits, k, &settings) else { continue };
        let ends = traj.evaluate(&[0.0, 1e-9, traj.duration() - 1e-9, traj.duration()]);
        for j in 0..dof {
            assert!((ends.q[j] - path[j]).abs() < 1e-9, "case {case}");
            assert!((ends.q[3 * dof + j] - path[path.len() - dof + j]).abs() < 1e-9, "case {case}");
            assert!(ends.qd[dof + j].abs() < 1e-6 && ends.qd[2 * dof + j].abs() < 1e-6, "case {case}");
        }
    }
}

/// The smallest per-joint (max-norm) distance from `p` to samples of `traj`.
fn closest_approach(traj: &Trajectory, p: &[f64], dt: f64) -> f64 {
    let s = traj.sample(Some(dt)).unwrap();
    s.q.chunks_exact(traj.dof)
        .map(|q| q.iter().zip(p).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max))
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn every_path_point_is_passed_within_the_tolerance() {
    let mut rng = Rng(4);
    for case in 0..cases() {
        let (path, dof, limits, k, settings) = random_case(&mut rng);
        let Ok(traj) = time_path(&path, dof, &limits, k, &settings) else { continue };
        assert!(traj.max_deviation <= settings.tolerance + 1e-8, "case {case}: bound {}", traj.max_deviation);
        let dt = 1e-3;
        // Sampling misses the closest point by at most half a step at the top speed.
        let sampling = 0.5 * dt * limits.max_velocity.iter().fold(0.0, |a: f64, b| a.max(*b)) * k;
        for p in path.chunks_exact(dof) {
            let d = closest_approach(&traj, p, dt);
            assert!(d <= settings.tolerance + sampling + 1e-8, "case {case}: {d} > {}", settings.tolerance);
        }
    }
}

#[test]
fn a_single_segment_takes_the_slowest_joints_minimum_time() {
    let mut rng = Rng(5);
    for _ in 0..cases() {
        let dof = 1 + rng.below(7);
        let limits = random_limits(&mut rng, dof);
        let path: Vec<f64> = (0..2 * dof).map(|_| rng.uniform(-3.0, 3.0)).collect();
        let traj = time_path(&path, dof, &limits, 1.0, &TrajectorySettings::default()).unwrap();
        let want = (0..dof)
            .map(|j| {
                let b = JointBounds {
                    velocity: limits.max_velocity[j],
                    acceleration: limits.max_acceleration[j],
                    jerk: limits.max_jerk[j],
                };
                b.min_time(path[dof + j] - path[j])
            })
            .fold(0.0, f64::max);
        assert!((traj.duration() - want).abs() < 1e-9 * want, "{} vs {want}", traj.duration());
    }
}

#[test]
fn the_speed_factor_divides_the_duration() {
    let mut rng = Rng(6);
    for _ in 0..cases() {
        let (path, dof, limits, _, settings) = random_case(&mut rng);
        let Ok(fast) = time_path(&path, dof, &limits, 1.0, &settings) else { continue };
        for k in [0.1, 0.5] {
            let slow = time_path(&path, dof, &limits, k, &settings).unwrap();
            assert!((slow.duration() - fast.duration() / k).abs() < 1e-9 * slow.duration());
            let (a, b) = (fast.evaluate(&[0.3 * fast.duration()]), slow.evaluate(&[0.3 * slow.duration()]));
            for j in 0..dof {
                assert!((a.q[j] - b.q[j]).abs() < 1e-9 && (a.qd[j] * k - b.qd[j]).abs() < 1e-9);
            }
        }
    }
}

#[test]
fn with_zero_tolerance_the_arm_stops_exactly_at_every_corner() {
    let limits = KinematicLimits {
        max_velocity: vec![1.0; 2],
        max_acceleration: vec![3.0; 2],
        max_jerk: vec![30.0; 2],
    };
    let path = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0];
    let settings = TrajectorySettings { control_period: 0.01, tolerance: 0.0 };
    let traj = time_path(&path, 2, &limits, 1.0, &settings).unwrap();
    let one = limits.max_velocity[0] / limits.max_acceleration[0] + 0.1 + 1.0;
    let at = traj.evaluate(&[one]);
    assert!((at.q[0] - 1.0).abs() < 1e-12 && at.q[1].abs() < 1e-12 && at.qd[0].abs() < 1e-12);
    assert!((traj.duration() - 2.0 * one).abs() < 1e-9);
}

#[test]
fn blending_a_dense_collinear_grid_path_is_as_fast_as_one_straight_move() {
    let limits = KinematicLimits {
        max_velocity: vec![1.5; 3],
        max_acceleration: vec![5.0; 3],
        max_jerk: vec![50.0; 3],
    };
    let path: Vec<f64> = (0..=20).flat_map(|i| [0.1 * i as f64, -0.1 * i as f64, 0.0]).collect();
    let traj = time_path(&path, 3, &limits, 1.0, &TrajectorySettings::default()).unwrap();
    let straight =
        time_path(&[0.0, 0.0, 0.0, 2.0, -2.0, 0.0], 3, &limits, 1.0, &TrajectorySettings::default()).unwrap();
    assert_eq!(traj.corners.len(), 6);
    assert!((traj.duration() - straight.duration()).abs() < 1e-9);
}

fn field_of(e: Error) -> String {
    match e {
        Error::Input { field, .. } => field,
        other => panic!("expected an input error, got {other:?}"),
    }
}

#[test]
fn bad_input_is_an_error_that_names_the_argument() {
    let limits = KinematicLimits {
        max_velocity: vec![1.0; 2],
        max_acceleration: vec![2.0; 2],
        max_jerk: vec![9.0; 2],
    };
    let s = TrajectorySettings::default();
    let call = |path: &[f64], limits: &KinematicLimits, k: f64, s: &TrajectorySettings| {
        field_of(time_path(path, 2, limits, k, s).unwrap_err())
    };
    assert_eq!(call(&[0.0, 0.0, f64::NAN, 1.0], &limits, 1.0, &s), "path[1][0]");
    assert_eq!(call(&[0.5, 0.5, 0.5, 0.5, 0.5, 0.5], &limits, 1.0, &s), "path");
    assert_eq!(call(&[0.5, 0.5], &limits, 1.0, &s), "path");
    assert_eq!(call(&[0.0, 0.0, 1.0], &limits, 1.0, &s), "path");
    let mut zero = limits.clone();
    zero.max_acceleration[1] = 0.0;
    assert_eq!(call(&[0.0, 0.0, 1.0, 1.0], &zero, 1.0, &s), "max_acceleration[1]");
    let mut negative = limits.clone();
    negative.max_jerk[0] = -1.0;
    assert_eq!(call(&[0.0, 0.0, 1.0, 1.0], &negative, 1.0, &s), "max_jerk[0]");
    for k in [0.0, -0.5, 1.5, f64::NAN] {
        assert_eq!(call(&[0.0, 0.0, 1.0, 1.0], &limits, k, &s), "speed");
    }
    let bad = TrajectorySettings { control_period: 0.0, tolerance: 0.05 };
    assert_eq!(call(&[0.0, 0.0, 1.0, 1.0], &limits, 1.0, &bad), "control_period");
    let bad = TrajectorySettings { control_period: 0.01, tolerance: -1.0 };
    assert_eq!(call(&[0.0, 0.0, 1.0, 1.0], &limits, 1.0, &bad), "tolerance");
}

#[test]
fn segment_speed_factors_keep_the_limits_and_slow_only_their_segments() {
    let mut rng = Rng(7);
    for case in 0..cases() {
        let (path, dof, limits, k, settings) = random_case(&mut rng);
        let n = path.len() / dof;
        let factors: Vec<f64> =
            (0..n - 1).map(|_| [1.0, 0.5, rng.uniform(0.05, 1.0)][rng.below(3)]).collect();
        let Ok(plain) = time_path(&path, dof, &limits, k, &settings) else { continue };
        let ones = vec![1.0; n - 1];
        let same = time_path_scaled(&path, dof, &limits, k, &settings, Some(&ones)).unwrap();
        assert_eq!(same.knots, plain.knots, "case {case}: all factors 1 is time_path");
        assert_eq!(same.coefficients, plain.coefficients, "case {case}");
        let traj = time_path_scaled(&path, dof, &limits, k, &settings, Some(&factors)).unwrap();
        let peaks = traj.peaks();
        for j in 0..dof {
            let slack = 1.0 + 1e-8;
            assert!(peaks.velocity[j] <= limits.max_velocity[j] * k * slack, "case {case}");
            assert!(peaks.acceleration[j] <= limits.max_acceleration[j] * k * k * slack, "case {case}");
            assert!(peaks.jerk[j] <= limits.max_jerk[j] * k.powi(3) * slack, "case {case}");
        }
        let end = &path[(n - 1) * dof..];
        assert!(traj.corners[traj.corners.len() - dof..].iter().zip(end).all(|(a, b)| (a - b).abs() < 1e-12));
    }
}

#[test]
fn a_single_segment_at_factor_c_is_the_unscaled_move_slowed_by_one_over_c() {
    let limits = KinematicLimits {
        max_velocity: vec![1.0, 2.0],
        max_acceleration: vec![2.0, 3.0],
        max_jerk: vec![10.0, 20.0],
    };
    let s = TrajectorySettings::default();
    let path = [0.0, 0.0, 1.0, -0.7];
    let plain = time_path(&path, 2, &limits, 1.0, &s).unwrap();
    let slow = time_path_scaled(&path, 2, &limits, 1.0, &s, Some(&[0.4])).unwrap();
    assert!((slow.duration() - plain.duration() / 0.4).abs() < 1e-9 * plain.duration());
    let (p, q) = (plain.peaks(), slow.peaks());
    for j in 0..2 {
        assert!((q.velocity[j] - 0.4 * p.velocity[j]).abs() < 1e-9);
    }
    let err = time_path_scaled(&path, 2, &limits, 1.0, &s, Some(&[0.0])).unwrap_err();
    assert_eq!(field_of(err), "segment_speeds[0]");
    let err = time_path_scaled(&path, 2, &limits, 1.0, &s, Some(&[1.0, 1.0])).unwrap_err();
    assert_eq!(field_of(err), "segment_speeds");
}
