//! Loop the PPO-update benchmark for profiling: `perf record target/release/examples/profile_update`.

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10);
    for _ in 0..n {
        println!("ppo_update_us {:.1}", rl::bench::ppo_update_us());
    }
}
