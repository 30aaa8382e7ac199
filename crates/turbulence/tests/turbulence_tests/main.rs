//! The integration tests of `windarena-turbulence`, one module per topic, built as one test binary
//! (a file there is built only once it is named below): each test binary links the whole dependency
//! graph at the release profile, and one link per crate instead of one per file saves most of the
//! suite's build time. One module's tests: `cargo test --release -p windarena-turbulence --test
//! turbulence_tests <module>::`.

mod properties;
mod reference;
