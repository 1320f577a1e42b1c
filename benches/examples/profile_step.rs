//! Steps a generated scene repeatedly, for `perf record`:
//! `cargo run --release -p aerate-benches --features examples --example profile_step -- splash 1000000 30 [bubbles]`
//! (with `AERATE_STEP_TIMES` set, it prints each step's time; with
//! `AERATE_NO_SEPARATE` set, the bubbles are not pushed apart; with
//! `AERATE_SEPARATE_ONLY` set, it times the separation stage alone).
//!
//! Scenes: `pool`, `splash`, `sheet` (at 4 cm, the bubbles at random through
//! the water at spacing-scaled radii), and `plume` and `raft` (a plunging
//! jet into a pool at 2 cm, the bubbles at physical sizes under it or at
//! the surface around it: `aerate_benches::Crowd`).

use aerate_benches::{Crowd, SPACING, crowd_water, warmed, with_bubbles, with_crowd};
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
    let bubbles: usize = args.get(4).and_then(|a| a.parse().ok()).unwrap_or(0);
    let apart = std::env::var_os("AERATE_NO_SEPARATE").is_none();
    let crowd = match scene {
        "plume" => Some(Crowd::Plume),
        "raft" => Some(Crowd::Raft),
        _ => None,
    };
    let (water, side, depth) = match scene {
        "pool" => (pool_of(SEED_1, n, SPACING), 0.0, 0.0),
        "sheet" => (sheet_of(SEED_1, n, SPACING), 0.0, 0.0),
        "plume" | "raft" => crowd_water(n),
        _ => (splash_of(SEED_1, n, SPACING), 0.0, 0.0),
    };
    let t = std::time::Instant::now();
    let mut sim = if let Some(kind) = crowd {
        with_crowd((&water, side, depth), kind, bubbles, |p| p.separate = apart)
    } else if bubbles > 0 {
        if !apart {
            aerate_benches::with_bubbles_edited(&water, bubbles, |p| p.separate = false)
        } else {
            with_bubbles(&water, bubbles)
        }
    } else {
        warmed(&water, 10)
    };
    eprintln!(
        "{scene}: {} particles, {} bubbles, set up in {:.1} s",
        water.len(),
        sim.bubbles().len(),
        t.elapsed().as_secs_f64()
    );
    let frame = WaterFrame::try_new(&water.positions, &water.velocities).expect("same lengths");
    if std::env::var_os("AERATE_SEPARATE_ONLY").is_some() {
        // The separation stage alone, on clones advanced and given the
        // water's velocities (as a step has them when it pushes apart).
        let mut best = f64::MAX;
        let mut rounds = 0;
        for _ in 0..steps {
            let mut s = sim.clone();
            s.bench_advance(1.0 / 25.0);
            s.bench_velocities(1.0 / 25.0);
            let t = std::time::Instant::now();
            rounds = s.bench_separate(1.0 / 25.0, 0);
            best = best.min(t.elapsed().as_secs_f64());
        }
        println!(
            "{scene} {n}: separation alone {:.2} ms (best of {steps}), {rounds} rounds",
            best * 1e3
        );
        return;
    }
    let verbose = std::env::var_os("AERATE_STEP_TIMES").is_some();
    let t = std::time::Instant::now();
    for _ in 0..steps {
        let s0 = std::time::Instant::now();
        let stats = sim.step(&frame, 1.0 / 25.0).expect("valid dt");
        if verbose {
            println!(
                "  {:.2} ms, {} alive, {} emitted, {} burst",
                s0.elapsed().as_secs_f64() * 1e3,
                stats.alive,
                stats.emitted,
                stats.burst
            );
        }
    }
    let per_step = t.elapsed().as_secs_f64() * 1e3 / steps as f64;
    let (near, over) = aerate_benches::contacts(&sim);
    println!(
        "{scene} {n}: {} bubbles, {per_step:.2} ms per step; {near} near pairs, {over} over 5%",
        sim.bubbles().len(),
    );
}
