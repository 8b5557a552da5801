//! Trajectories: minimum-time, jerk-limited timing of a joint path (Sec. 6.1.1, eqs. 13-14).
