//! The hot paths allocate nothing after construction, counted with the tracking allocator
//! (`alloc_count`): the steady-state farm evaluation and a whole serial-refine optimisation
//! (`optimize_into`), and sampling turbulence (a frozen Mann box and white noise).

use crate::alloc_count;
use physics::steady::{Inflow, SerialRefine, SteadyWakeModel};
use physics::{Layout, Turbine};
use std::sync::Arc;
use turbulence::{generate_mann, FrozenField, MannParams, RandomTurbulence};

fn allocations_in(f: impl FnOnce()) -> usize {
    alloc_count::start();
    f();
    alloc_count::stop();
    alloc_count::count()
}

#[test]
fn evaluation_and_optimisation_do_not_allocate() {
    let model = SteadyWakeModel::pywake_default(Turbine::v80());
    let mut farm = model.farm(Layout::grid(4, 4, 560.0, 400.0).unwrap());
    let yaw = [10.0; 16];
    let mut setpoints = [0.0; 16];
    let opt = SerialRefine::default();
    let n = allocations_in(|| {
        for wd in [270.0, 273.5, 10.0] {
            let inflow = Inflow::new(8.0, wd);
            farm.evaluate(&inflow, &yaw).unwrap();
            opt.optimize_into(&mut farm, &inflow, &mut setpoints)
                .unwrap();
        }
    });
    assert_eq!(n, 0, "{n} allocations in the hot path");
    // The counter works: an owned result does allocate.
    assert!(allocations_in(|| drop(farm.result())) > 0);
}

#[test]
fn sampling_does_not_allocate() {
    let p = MannParams {
        n: [64, 8, 8],
        spacing: [2.0, 4.0, 4.0],
        ..MannParams::default()
    };
    let field = FrozenField::new(Arc::new(generate_mann(&p).unwrap()), 8.0, [0.0; 3]).unwrap();
    let mut noise = RandomTurbulence::new(0.1, 8.0, 3).unwrap();
    let mut out = [[0.0; 3]; 7];
    let mut acc = 0.0;
    let n = allocations_in(|| {
        for i in 0..1000 {
            let x = i as f64 * 3.7 - 500.0;
            acc += field.velocity(x, -0.3 * x, 0.1 * x, i as f64)[0];
            acc += field.boxed().sample(x, x, x)[1];
            acc += noise.next_velocity()[2];
            noise.fill(&mut out);
        }
    });
    assert!(acc.is_finite());
    assert_eq!(n, 0, "allocations while sampling");
}
