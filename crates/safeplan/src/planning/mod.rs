//! Search: best-first over a grid of the gross-motion joints (Sec. 2.1, 3), backwards search
//! (Sec. 4), smoothing, and the baselines.
