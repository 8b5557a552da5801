//! The customary quadratic potentials: goal (eq. 9), obstacle (eq. 10) and posture (eq. 12).

/// eq. 9: f_G = D_G^2 / 2, with D_G the end effector's distance to the goal [m].
#[inline]
pub fn goal_potential(goal_distance: f64) -> f64 {
    0.5 * goal_distance * goal_distance
}

/// eq. 10: f_O = (1/D_O - 1/D_Omin)^2 / 2 inside the influence distance D_Omin, else 0.
/// Infinite at contact (D_O <= 0).
#[inline]
pub fn obstacle_potential(obstacle_distance: f64, influence_distance: f64) -> f64 {
    if obstacle_distance > influence_distance {
        0.0
    } else if obstacle_distance <= 0.0 {
        f64::INFINITY
    } else {
        let x = 1.0 / obstacle_distance - 1.0 / influence_distance;
        0.5 * x * x
    }
}

/// eq. 12 for one joint: 0 inside [quad_min, quad_max], quadratic outside.
#[inline]
pub fn posture_potential_joint(q: f64, quad_min: f64, quad_max: f64) -> f64 {
    if q < quad_min {
        0.5 * (q - quad_min) * (q - quad_min)
    } else if q > quad_max {
        0.5 * (quad_max - q) * (quad_max - q)
    } else {
        0.0
    }
}

/// eq. 12 summed over the joints: the bounds are `center[i] -+ half_width` (the quadrant
/// centred on the intermediate location's joint angle).
pub fn posture_potential(q: &[f64], center: &[f64], half_width: f64) -> f64 {
    q.iter().zip(center).map(|(q, c)| posture_potential_joint(*q, c - half_width, c + half_width)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn obstacle_potential_vanishes_beyond_the_influence_distance() {
        assert_eq!(obstacle_potential(0.2, 0.15), 0.0);
        assert_eq!(obstacle_potential(0.15, 0.15), 0.0);
        assert!((obstacle_potential(0.1, 0.2) - 0.5 * 25.0).abs() < 1e-12);
        assert!(obstacle_potential(0.0, 0.2).is_infinite());
    }

    #[test]
    fn posture_potential_is_zero_inside_the_quadrant() {
        assert_eq!(posture_potential(&[0.1, -0.2], &[0.0, 0.0], 0.5), 0.0);
        assert!((posture_potential(&[1.0], &[0.0], 0.5) - 0.125).abs() < 1e-15);
        assert!((posture_potential(&[-1.0], &[0.0], 0.5) - 0.125).abs() < 1e-15);
    }
}
