//! The Python original's reference data (`shared/reference/data/`, README there), for the
//! workspace's tests. `shared/` sits beside the repository, in development and in CI.

use std::collections::HashMap;

/// Path of a file in `shared/reference/data/`; `shared/` sits beside the repository.
pub fn data_path(name: &str) -> String {
    // This crate lives at crates/testdata, so shared/ is three levels up.
    let path = format!(
        "{}/../../../shared/reference/data/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    assert!(
        std::path::Path::new(&path).is_file(),
        "reference file {path} is missing: clone the repository with `shared/` beside it"
    );
    path
}

/// All rows of a reference CSV as column-name → number maps (non-numbers such as `nan` are
/// left out).
pub fn read_rows(name: &str) -> Vec<HashMap<String, f64>> {
    let mut rdr = csv::Reader::from_path(data_path(name)).expect("readable CSV");
    let headers = rdr.headers().expect("header row").clone();
    rdr.records()
        .map(|rec| {
            let rec = rec.expect("well-formed row");
            headers
                .iter()
                .zip(rec.iter())
                .filter_map(|(h, v)| {
                    v.trim()
                        .parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .map(|v| (h.to_string(), v))
                })
                .collect()
        })
        .collect()
}
