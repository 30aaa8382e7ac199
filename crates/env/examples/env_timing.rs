//! Wall time of the environment's reset and step and the vectorised throughput (2 turbines,
//! procedural noise, paper settings): `cargo run --release -p windarena-env --example env_timing`.

fn main() {
    println!(
        "dwm step alone {:.1} µs",
        physics::dwm::bench::dwm_step_us(physics::Layout::paper(80.0), 5, 200)
    );
    println!(
        "env step {:.1} µs (median of 10 × 100), reset {:.1} ms (median of 10), 6 envs {:.0} steps/s",
        env::bench::env_step_us(10, 100),
        env::bench::reset_ms(10),
        env::bench::vec_env_steps_per_s(6, 200)
    );
}
