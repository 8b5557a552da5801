//! Cost terms of the paper: goal (eq. 9), obstacle (eq. 10), danger (eqs. 2-8), posture
//! (eq. 12) and their weighted sum J (eq. 11).
