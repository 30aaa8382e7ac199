//! Print the learner's benchmark figures as JSON: `cargo run -p windarena-rl --release --example bench`.

fn main() {
    let b = rl::bench::run();
    println!(
        "{}",
        serde_json::to_string_pretty(&b).expect("serialisable")
    );
}
