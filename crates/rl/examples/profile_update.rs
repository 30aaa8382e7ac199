//! Loop the PPO-update benchmark for profiling: `perf record target/release/examples/profile_update [N] [sa]`
//! (`sa`: the update with SA-PPO's regulariser).

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(10);
    let sa = args.next().as_deref() == Some("sa");
    for _ in 0..n {
        if sa {
            println!(
                "sa_ppo_update_us {:.1}",
                rl::bench::sa_ppo_update_us_with(3, false)
            );
        } else {
            println!("ppo_update_us {:.1}", rl::bench::ppo_update_us());
        }
    }
}
