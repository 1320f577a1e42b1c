//! Steps a generated scene repeatedly, for `perf record`:
//! `cargo run --release -p aerate-benches --example profile_step -- splash 1000000 30 [bubbles]`.

use aerate_benches::{SPACING, warmed, with_bubbles};
use aerate_core::WaterFrame;
use aerate_tests::scenes::{pool_of, sheet_of, splash_of};
use aerate_tests::seeds::SEED_1;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scene = args.get(1).map_or("splash", String::as_str);
    let n: usize = args
        .get(2)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1_000_000);
    let steps: usize = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(30);
    let water = match scene {
        "pool" => pool_of(SEED_1, n, SPACING),
        "sheet" => sheet_of(SEED_1, n, SPACING),
        _ => splash_of(SEED_1, n, SPACING),
    };
    let bubbles: usize = args.get(4).and_then(|a| a.parse().ok()).unwrap_or(0);
    let mut sim = if bubbles > 0 {
        with_bubbles(&water, bubbles)
    } else {
        warmed(&water, 10)
    };
    let frame = WaterFrame::try_new(&water.positions, &water.velocities).expect("same lengths");
    let t = std::time::Instant::now();
    for _ in 0..steps {
        sim.step(&frame, 1.0 / 25.0).expect("valid dt");
    }
    println!(
        "{scene} {n}: {} bubbles, {:.2} ms per step",
        sim.bubbles().len(),
        t.elapsed().as_secs_f64() * 1e3 / steps as f64
    );
}
