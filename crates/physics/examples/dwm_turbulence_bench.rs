//! Time of one DWM step in a Mann box against the laminar step, and the memory a turbulent
//! farm adds (docs/turbulence.md#the-dwm-coupling):
//! `cargo run --release -p windarena-physics --example dwm_turbulence_bench`.
//! The box is 2048 × 64 × 32 points at (4, 8, 8) m (L 33.6 m, Γ 3.9, seed 1), scaled to TI 0.07
//! at 6.5 m/s and offset so that the farm sits inside it; white noise is TI 0.07.

use physics::dwm::bench::{dwm_step_us, dwm_turbulent_step_us};
use physics::dwm::{DwmConfig, DwmFarm, TurbulentInflow};
use physics::{Layout, Turbine};
use std::sync::Arc;
use turbulence::{generate_mann, FrozenField, MannParams, RandomTurbulence};

fn main() {
    let p = MannParams {
        n: [2048, 64, 32],
        spacing: [4.0, 8.0, 8.0],
        ..MannParams::default()
    };
    let mut b = generate_mann(&p).expect("valid box");
    b.scale_to_ti(0.07, 6.5).expect("box has a spectrum");
    let boxed = Arc::new(b);
    let field = FrozenField::new(boxed.clone(), 6.5, [-500.0, -256.0, 0.0]).expect("valid");
    let (batches, steps) = (15, 40);
    for desc in ["paper", "3x3", "5x5"] {
        let layout = Layout::from_spec(desc, 80.0).expect("layout");
        let lam = dwm_step_us(layout.clone(), batches, steps);
        let mann = dwm_turbulent_step_us(
            layout.clone(),
            TurbulentInflow::Frozen(field.clone()),
            batches,
            steps,
        );
        let noise = dwm_turbulent_step_us(
            layout,
            RandomTurbulence::new(0.07, 6.5, 1).expect("valid").into(),
            batches,
            steps,
        );
        println!(
            "{desc}: laminar {lam:.1} µs, Mann box {mann:.1} µs ({:.2}×), white noise {noise:.1} µs ({:.2}×)",
            mann / lam,
            noise / lam
        );
    }
    let farm = DwmFarm::new(
        Turbine::v80(),
        Layout::paper(80.0),
        6.5,
        270.0,
        DwmConfig::default(),
    )
    .expect("valid");
    let n = boxed.n();
    println!(
        "box {n:?}: {:.1} MB, shared through the Arc; a farm adds a TurbulentInflow ({} bytes) \
         and two f64 inline (its DwmFarm struct is {} bytes; the particles dominate, as laminar)",
        (3 * 4 * n[0] * n[1] * n[2]) as f64 / 1048576.0,
        std::mem::size_of::<TurbulentInflow>(),
        std::mem::size_of_val(&farm),
    );
}
