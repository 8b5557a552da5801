use safeplan::inertia::{inertia_measure, mass_properties};
use safeplan::kinematics::{forward_kinematics, jacobian};
use safeplan::robot::builtin;

#[test]
fn puma560_total_mass_is_corkes_23_45_kg() {
    let r = builtin::puma560().unwrap();
    assert!((r.total_mass - 23.45).abs() < 1e-12);
}

#[test]
fn crs_a465_home_points_straight_up() {
    let r = builtin::crs_a465().unwrap();
    let f = forward_kinematics(&r, &r.home).unwrap();
    let t = f.tool.translation;
    assert!(t[0].abs() < 1e-12 && t[1].abs() < 1e-12, "{t:?}");
    assert!((t[2] - (0.330 + 0.305 + 0.330 + 0.076)).abs() < 1e-12, "{t:?}");
}

#[test]
fn puma560_ready_pose_points_straight_up() {
    let r = builtin::puma560().unwrap();
    let f = forward_kinematics(&r, &r.home).unwrap();
    let t = f.tool.translation;
    assert!((t[2] - (0.4318 + 0.4318)).abs() < 1e-9, "{t:?}");
}

#[test]
fn sagittal_inertia_is_unchanged_when_only_joint_1_rotates() {
    for r in [builtin::puma560().unwrap(), builtin::crs_a465().unwrap(), builtin::planar3().unwrap()] {
        let mut q: Vec<f64> = (0..r.dof()).map(|i| 0.3 + 0.2 * i as f64).collect();
        let f = forward_kinematics(&r, &q).unwrap();
        let a = inertia_measure(&r, &f, &mass_properties(&r, &f).base_inertia);
        q[0] += 1.1;
        let f = forward_kinematics(&r, &q).unwrap();
        let b = inertia_measure(&r, &f, &mass_properties(&r, &f).base_inertia);
        assert!((a - b).abs() < 1e-12 * a.max(1.0), "{}: {a} vs {b}", r.name);
    }
}

#[test]
fn jacobian_matches_finite_differences_of_the_tool_position() {
    let r = builtin::puma560().unwrap();
    let q = [0.1, 0.7, -1.2, 0.4, 0.9, -0.3];
    let j = jacobian(&r, &q, r.dof() + 1, [0.0; 3]).unwrap();
    let h = 1e-6;
    for i in 0..6 {
        let mut qp = q;
        qp[i] += h;
        let mut qm = q;
        qm[i] -= h;
        let p = forward_kinematics(&r, &qp).unwrap().tool.translation;
        let m = forward_kinematics(&r, &qm).unwrap().tool.translation;
        for k in 0..3 {
            let fd = (p[k] - m[k]) / (2.0 * h);
            assert!((fd - j[i][k]).abs() < 1e-7, "col {i} row {k}: {fd} vs {}", j[i][k]);
        }
    }
}
