//! The Python original's reference data (`crates/testdata/data/`, its README says what produced
//! each file, with which versions), for the workspace's tests. Everything lives in the
//! repository: a clone needs nothing beside it.

use std::collections::HashMap;

/// Path of a file in this crate's `data/` folder.
pub fn data_path(name: &str) -> String {
    let path = format!("{}/data/{name}", env!("CARGO_MANIFEST_DIR"));
    assert!(
        std::path::Path::new(&path).is_file(),
        "reference file {path} is missing from the repository"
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
