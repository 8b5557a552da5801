//! The danger criterion (Sec. 2.1): sum-based (eqs. 2-4) and product-based (eqs. 5-8).

use crate::error::{Error, Result};

/// Which danger criterion, with the parameters that belong to it alone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DangerCriterion {
    /// eq. 4: DC = W_i I_s / m + W_d f_CM(D_CM), with W_i + W_d = 1.
    Sum {
        /// W_i, weight of the inertia factor (eq. 4).
        inertia_weight: f64,
        /// W_d, weight of the distance factor (eq. 4); W_i + W_d = 1.
        distance_weight: f64,
        /// eps: where f_CM is capped near D_min [m] (eq. 3). Ours: 0.01 m.
        epsilon: f64,
        /// m: total mass of the robot [kg] (eq. 2).
        mass: f64,
    },
    /// eq. 8: DC = (I_s / I_max) k (1/D_CM - 1/D_max)^2.
    Product {
        /// I_max: the largest safe inertia [kg m^2] (eq. 5); the paper uses the robot's
        /// largest inertia (Sec. 2.1.2).
        max_inertia: f64,
    },
}

/// The danger criterion's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DangerSettings {
    /// Sum or product criterion.
    pub criterion: DangerCriterion,
    /// D_min: the smallest allowed distance between the robot's and the person's CoMs [m]
    /// (eqs. 3, 7). Ours: 0.3 m by default.
    pub min_distance: f64,
    /// D_max: the CoM distance beyond which the distance factor vanishes [m] (eqs. 3, 6).
    /// Ours: 1.5 m by default.
    pub max_distance: f64,
}

/// Ours: D_min = 0.3 m.
pub const DEFAULT_MIN_DISTANCE: f64 = 0.3;
/// Ours: D_max = 1.5 m.
pub const DEFAULT_MAX_DISTANCE: f64 = 1.5;

impl Default for DangerSettings {
    fn default() -> Self {
        DangerSettings {
            criterion: DangerCriterion::Product { max_inertia: 1.0 },
            min_distance: DEFAULT_MIN_DISTANCE,
            max_distance: DEFAULT_MAX_DISTANCE,
        }
    }
}

impl DangerSettings {
    /// Checks the ranges of every parameter.
    pub fn validate(&self) -> Result<()> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::input(name, v, "must be finite and > 0"))
            }
        };
        positive("danger.min_distance", self.min_distance)?;
        positive("danger.max_distance", self.max_distance)?;
        if self.min_distance >= self.max_distance {
            return Err(Error::input(
                "danger.min_distance",
                self.min_distance,
                format!("D_min must be below D_max = {}", self.max_distance),
            ));
        }
        match self.criterion {
            DangerCriterion::Sum { inertia_weight, distance_weight, epsilon, mass } => {
                for (name, v) in
                    [("danger.inertia_weight", inertia_weight), ("danger.distance_weight", distance_weight)]
                {
                    if !(v.is_finite() && v >= 0.0) {
                        return Err(Error::input(name, v, "must be >= 0"));
                    }
                }
                if ((inertia_weight + distance_weight) - 1.0).abs() > 1e-9 {
                    return Err(Error::input(
                        "danger.inertia_weight",
                        inertia_weight,
                        format!("W_i + W_d must be 1 (eq. 4), got {}", inertia_weight + distance_weight),
                    ));
                }
                positive("danger.epsilon", epsilon)?;
                positive("danger.mass", mass)
            }
            DangerCriterion::Product { max_inertia } => positive("danger.max_inertia", max_inertia),
        }
    }
}

/// eq. 2: f_I,sum = I_s / m.
#[inline]
pub fn inertia_factor_sum(inertia: f64, mass: f64) -> f64 {
    inertia / mass
}

/// eq. 3: the repulsion between the robot's and the person's CoMs, on D_CMO = |D_CM - D_min|.
/// Capped at 1/(2 eps) for D_CMO <= eps; 0 for D_CMO >= D_max.
///
/// The printed eq. 3 reads 1 / (2 (1/D_CMO - 1/D_max)^2) in the middle branch, which would
/// grow with distance and jump at eps; we use (1/D_CMO - 1/D_max)^2 / 2, the customary
/// obstacle potential the text describes ("analogous to an obstacle potential field acting
/// between the centers of mass"), which is continuous at D_max.
#[inline]
pub fn com_factor_sum(com_distance: f64, min_distance: f64, max_distance: f64, epsilon: f64) -> f64 {
    let d = (com_distance - min_distance).abs();
    if d <= epsilon {
        let x = 1.0 / epsilon - 1.0 / max_distance;
        0.5 * x * x
    } else if d < max_distance {
        let x = 1.0 / d - 1.0 / max_distance;
        0.5 * x * x
    } else {
        0.0
    }
}

/// eq. 7: k = (D_min D_max / (D_min - D_max))^2, so that f_CM,prod(D_min) = 1.
#[inline]
pub fn k_product(min_distance: f64, max_distance: f64) -> f64 {
    let x = min_distance * max_distance / (min_distance - max_distance);
    x * x
}

/// eq. 5: f_I,prod = I_s / I_max.
#[inline]
pub fn inertia_factor_product(inertia: f64, max_inertia: f64) -> f64 {
    inertia / max_inertia
}

/// eq. 6: f_CM,prod = k (1/D_CM - 1/D_max)^2 for D_CM <= D_max, else 0.
#[inline]
pub fn com_factor_product(com_distance: f64, min_distance: f64, max_distance: f64) -> f64 {
    if com_distance > max_distance {
        return 0.0;
    }
    if com_distance <= 0.0 {
        return f64::INFINITY;
    }
    let x = 1.0 / com_distance - 1.0 / max_distance;
    k_product(min_distance, max_distance) * x * x
}

/// The danger criterion DC: eq. 4 (sum) or eq. 8 (product).
#[inline]
pub fn danger(settings: &DangerSettings, inertia: f64, com_distance: f64) -> f64 {
    let (dmin, dmax) = (settings.min_distance, settings.max_distance);
    match settings.criterion {
        DangerCriterion::Sum { inertia_weight, distance_weight, epsilon, mass } => {
            inertia_weight * inertia_factor_sum(inertia, mass)
                + distance_weight * com_factor_sum(com_distance, dmin, dmax, epsilon)
        }
        DangerCriterion::Product { max_inertia } => {
            inertia_factor_product(inertia, max_inertia) * com_factor_product(com_distance, dmin, dmax)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn product_distance_factor_is_one_at_d_min_and_zero_at_d_max() {
        assert!((com_factor_product(0.3, 0.3, 1.5) - 1.0).abs() < 1e-12);
        assert!(com_factor_product(1.5, 0.3, 1.5).abs() < 1e-15);
        assert_eq!(com_factor_product(2.0, 0.3, 1.5), 0.0);
        assert!(com_factor_product(0.2, 0.3, 1.5) > 1.0);
    }

    #[test]
    fn product_danger_is_one_at_max_inertia_and_min_distance() {
        let s =
            DangerSettings { criterion: DangerCriterion::Product { max_inertia: 4.0 }, ..Default::default() };
        assert!((danger(&s, 4.0, s.min_distance) - 1.0).abs() < 1e-12);
        assert!((danger(&s, 2.0, s.min_distance) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn sum_distance_factor_is_capped_near_d_min_and_vanishes_far_away() {
        let cap = com_factor_sum(0.3, 0.3, 1.5, 0.01);
        assert!((cap - 0.5 * (100.0 - 1.0 / 1.5_f64).powi(2)).abs() < 1e-9);
        assert_eq!(com_factor_sum(0.3 + 1.6, 0.3, 1.5, 0.01), 0.0);
        assert!(com_factor_sum(0.5, 0.3, 1.5, 0.01) > com_factor_sum(0.8, 0.3, 1.5, 0.01));
    }

    #[test]
    fn sum_weights_must_add_to_one() {
        let s = DangerSettings {
            criterion: DangerCriterion::Sum {
                inertia_weight: 0.5,
                distance_weight: 0.6,
                epsilon: 0.01,
                mass: 1.0,
            },
            ..Default::default()
        };
        assert!(s.validate().is_err());
    }
}
