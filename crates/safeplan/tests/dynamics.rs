//! M(q) by CRBA and the effective mass, against identities that do not use CRBA: the kinetic
//! energy summed link by link from Jacobians, and the effective mass as the least kinetic
//! energy that gives the point unit speed along u. Seeded configurations of every built-in;
//! the count is a knob: SAFEPLAN_DYNAMICS_CASES.

use safeplan::dynamics::{effective_mass, effective_mass_batch, mass_matrix, mass_matrix_batch, PointQuery};
use safeplan::kinematics::{forward_kinematics, jacobian};
use safeplan::math::{mat_vec, rotate_symmetric, Vec3};
use safeplan::robot::{builtin, Robot};
use safeplan::Error;

mod common;
use common::Rng;

fn cases() -> usize {
    common::cases("SAFEPLAN_DYNAMICS_CASES", 200)
}

fn robots() -> Vec<Robot> {
    ["planar3", "puma560", "crs_a465"].iter().map(|n| builtin::by_name(n).unwrap()).collect()
}

fn quadratic(m: &[f64], x: &[f64]) -> f64 {
    let n = x.len();
    (0..n).map(|i| (0..n).map(|j| x[i] * m[i * n + j] * x[j]).sum::<f64>()).sum()
}

/// J qd for a Jacobian given as columns.
fn twist(columns: &[[f64; 6]], qd: &[f64]) -> [f64; 6] {
    let mut out = [0.0; 6];
    for (c, v) in columns.iter().zip(qd) {
        for r in 0..6 {
            out[r] += c[r] * v;
        }
    }
    out
}

/// sum over links of 0.5 m |v_c|^2 + 0.5 w^T I w, from each link's Jacobian at its CoM.
fn kinetic_energy_link_by_link(robot: &Robot, q: &[f64], qd: &[f64]) -> f64 {
    let frames = forward_kinematics(robot, q).unwrap();
    let mut energy = 0.0;
    for (i, link) in robot.links.iter().enumerate() {
        let t = twist(&jacobian(robot, q, i + 1, link.com).unwrap(), qd);
        let (v, w): (Vec3, Vec3) = ([t[0], t[1], t[2]], [t[3], t[4], t[5]]);
        let iw = mat_vec(&rotate_symmetric(&frames.links[i + 1].rotation, &link.inertia), w);
        energy += 0.5 * link.mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        energy += 0.5 * (w[0] * iw[0] + w[1] * iw[1] + w[2] * iw[2]);
    }
    energy
}

#[test]
fn kinetic_energy_from_the_mass_matrix_equals_the_sum_over_links() {
    let mut rng = Rng(17);
    for robot in robots() {
        for _ in 0..cases() {
            let (q, qd) = (rng.q(&robot), rng.vec(robot.dof()));
            let from_m = 0.5 * quadratic(&mass_matrix(&robot, &q).unwrap(), &qd);
            let summed = kinetic_energy_link_by_link(&robot, &q, &qd);
            assert!(
                (from_m - summed).abs() <= 1e-12 * (1.0 + summed),
                "{}: {from_m} vs {summed}",
                robot.name
            );
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut rng = Rng(3);
    for robot in robots() {
        let n = robot.dof();
        for _ in 0..cases() {
            let m = mass_matrix(&robot, &rng.q(&robot)).unwrap();
            for i in 0..n {
                for j in 0..n {
                    assert_eq!(m[i * n + j], m[j * n + i]);
                }
            }
            assert!(quadratic(&m, &rng.vec(n)) > 0.0);
        }
    }
}

#[test]
fn effective_mass_is_the_least_twice_kinetic_energy_that_moves_the_point_at_unit_speed_along_u() {
    let mut rng = Rng(5);
    for robot in robots() {
        let n = robot.dof();
        for _ in 0..cases() {
            let q = rng.q(&robot);
            let u = rng.vec(3);
            let u = [u[0], u[1], u[2]];
            let point = [0.05, -0.02, 0.03];
            let m_u = effective_mass(&robot, &q, n + 1, point, u).unwrap();
            let m = mass_matrix(&robot, &q).unwrap();
            let j = jacobian(&robot, &q, n + 1, point).unwrap();
            let norm_u = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
            let a: Vec<f64> = j.iter().map(|c| (c[0] * u[0] + c[1] * u[1] + c[2] * u[2]) / norm_u).collect();
            // Any qd scaled to unit speed along u costs at least m_u (equality at M^-1 a).
            let qd = rng.vec(n);
            let speed: f64 = a.iter().zip(&qd).map(|(x, y)| x * y).sum();
            let scaled: Vec<f64> = qd.iter().map(|v| v / speed).collect();
            assert!(quadratic(&m, &scaled) >= m_u * (1.0 - 1e-9), "{}", robot.name);
            assert!(m_u > 0.0 && m_u.is_finite());
        }
    }
}

#[test]
fn effective_mass_of_a_point_on_the_base_is_infinite() {
    let robot = builtin::puma560().unwrap();
    let m_u = effective_mass(&robot, &robot.home, 0, [0.3, 0.0, 0.0], [1.0, 0.0, 0.0]).unwrap();
    assert_eq!(m_u, f64::INFINITY);
}

#[test]
fn batched_calls_equal_single_calls_bit_for_bit() {
    let robot = builtin::crs_a465().unwrap();
    let mut rng = Rng(9);
    let n = robot.dof();
    let qs: Vec<f64> = (0..8).flat_map(|_| rng.q(&robot)).collect();
    let mut ms = vec![0.0; 8 * n * n];
    mass_matrix_batch(&robot, &qs, &mut ms).unwrap();
    let query = PointQuery::new(&robot, 4, [0.0, 0.1, 0.0], [0.0, 0.0, 2.0], "").unwrap();
    let mut out = vec![0.0; 8];
    effective_mass_batch(&robot, &qs, &[query], &mut out).unwrap();
    for (k, q) in qs.chunks_exact(n).enumerate() {
        assert_eq!(mass_matrix(&robot, q).unwrap(), ms[k * n * n..(k + 1) * n * n]);
        assert_eq!(effective_mass(&robot, q, 4, [0.0, 0.1, 0.0], [0.0, 0.0, 1.0]).unwrap(), out[k]);
    }
}

#[test]
fn bad_queries_are_input_errors_naming_the_field() {
    let robot = builtin::planar3().unwrap();
    let q = robot.home.clone();
    let field = |e: Error| match e {
        Error::Input { field, .. } => field,
        other => panic!("{other:?}"),
    };
    assert_eq!(field(effective_mass(&robot, &q, 9, [0.0; 3], [1.0, 0.0, 0.0]).unwrap_err()), "link");
    assert_eq!(field(effective_mass(&robot, &q, 1, [0.0; 3], [0.0; 3]).unwrap_err()), "direction");
    assert_eq!(
        field(effective_mass(&robot, &q, 1, [f64::NAN, 0.0, 0.0], [1.0, 0.0, 0.0]).unwrap_err()),
        "point"
    );
    assert_eq!(field(mass_matrix(&robot, &[0.0]).unwrap_err()), "q");
}

#[test]
fn a_robot_whose_last_joint_moves_no_inertia_is_a_model_error_naming_the_joint() {
    let robot = builtin::planar3().unwrap();
    let mut links = robot.links.clone();
    let last = links.len() - 1;
    links[last].mass = 0.0;
    links[last].inertia = [[0.0; 3]; 3];
    let options = safeplan::robot::RobotOptions { allow_massless: true, ..Default::default() };
    let massless = Robot::new("tip_massless", robot.joints.clone(), links, options).unwrap();
    match effective_mass(&massless, &massless.home, 3, [0.0; 3], [1.0, 0.0, 0.0]) {
        Err(Error::Model { field, .. }) => assert_eq!(field, format!("joints[{last}]")),
        other => panic!("{other:?}"),
    }
}
