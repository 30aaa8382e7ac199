//! `DwmFarm::estimated_bytes` against the heap a farm really holds, counted with the tracking
//! allocator (`alloc_count`): the estimate callers use to refuse a farm too large for memory
//! must be close.

use crate::alloc_count;
use physics::dwm::{DwmConfig, DwmFarm};
use physics::{Layout, Turbine};

#[test]
fn estimate_matches_the_heap_of_a_built_and_stepped_farm() {
    for (nx, ny, wd) in [(2, 1, 270.0), (4, 3, 270.0), (6, 6, 250.0)] {
        let turbine = Turbine::v80();
        let layout = Layout::grid(nx, ny, 560.0, 400.0).unwrap();
        let cfg = DwmConfig::default();
        let estimate = DwmFarm::estimated_bytes(&turbine, &layout, wd, &cfg).unwrap() as f64;
        alloc_count::start();
        let mut farm = DwmFarm::new(turbine, layout, 6.5, wd, cfg).unwrap();
        for _ in 0..40 {
            farm.step();
        }
        let live = alloc_count::live() as f64 + std::mem::size_of::<DwmFarm>() as f64;
        alloc_count::stop();
        let ratio = live / estimate;
        eprintln!("{nx}x{ny} at {wd}°: {live} B held, {estimate} B estimated ({ratio:.3})");
        assert!(
            (0.95..1.1).contains(&ratio),
            "{nx}x{ny}: farm holds {live} B, estimate {estimate} B (ratio {ratio:.3})"
        );
        drop(farm);
    }
}
