//! FK + CoM + I_b for the PUMA560 over a batch, timed in Rust alone (no Python).
//! `cargo run --release --example bench_kinematics`

use safeplan::batch::{mass_properties_batch, MassPropertiesOut};
use safeplan::robot::builtin::puma560;
use std::time::Instant;

fn main() {
    let robot = puma560().expect("built-in model is valid");
    let n = 100_000;
    let mut state = 12345u64;
    let q: Vec<f64> = (0..n * 6)
        .map(|_| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 5.0
        })
        .collect();
    let (mut com, mut ib, mut m) = (vec![0.0; 3 * n], vec![0.0; 9 * n], vec![0.0; n]);
    let mut per = Vec::new();
    for _ in 0..15 {
        let t0 = Instant::now();
        let out = MassPropertiesOut { com: &mut com, base_inertia: &mut ib, measure: &mut m };
        mass_properties_batch(&robot, &q, out).expect("valid batch");
        per.push(t0.elapsed().as_nanos() as f64 / n as f64);
    }
    per.sort_by(f64::total_cmp);
    let mut frames = safeplan::kinematics::Frames::new(&robot);
    let t0 = Instant::now();
    let mut acc = 0.0;
    for qi in q.chunks_exact(6) {
        safeplan::kinematics::forward_kinematics_into(&robot, qi, &mut frames);
        acc += frames.tool.translation[0];
    }
    println!("FK only: {:.0} ns ({acc})", t0.elapsed().as_nanos() as f64 / n as f64);
    let t0 = Instant::now();
    let mut p = safeplan::math::Pose::IDENTITY;
    let post = robot.joints[2].post;
    for _ in 0..n * 6 {
        p = p.compose(&post);
    }
    println!(
        "compose chain: {:.0} ns per 6 ({:?})",
        t0.elapsed().as_nanos() as f64 / n as f64,
        p.translation
    );
    let t0 = Instant::now();
    for qi in q.chunks_exact(6) {
        for v in qi {
            acc += v.sin_cos().0;
        }
    }
    println!("6 sin_cos: {:.0} ns ({acc})", t0.elapsed().as_nanos() as f64 / n as f64);
    println!("engine only, batched: median {:.0} ns, p90 {:.0} ns per configuration", per[7], per[13]);
}

#[allow(dead_code)]
fn fk_only() {}
