//! One box per description, shared by every farm of the process: generating a Mann box takes
//! about a second (docs/turbulence.md#performance), a hundred times an episode, and a box is
//! tens of MB, so the environment copies of a run (and their baselines) hold one `Arc` each
//! instead of a box each. A box lives while a farm uses it; besides, the cache keeps the
//! [`KEPT`] most recently asked-for boxes alive, so that an environment that checks its farm
//! and then drops it, or a run's next stage, does not make the box again.

use super::field::{Boundary, TurbulenceBox};
use super::mann::{generate_mann, MannParams};
use super::TurbulenceError;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, Weak};

/// What a cached box was made from.
#[derive(Debug, Clone, PartialEq)]
enum Source {
    Mann(MannParams),
    Hawc2 {
        base: PathBuf,
        n: [usize; 3],
        spacing: [f64; 3],
    },
}

/// Boxes kept alive by the cache when no farm holds them (the most recently asked for).
pub const KEPT: usize = 2;

struct Cache {
    /// Every box some farm may still hold.
    weak: Vec<(Source, Weak<TurbulenceBox>)>,
    /// The most recently asked-for boxes, newest last.
    recent: Vec<(Source, Arc<TurbulenceBox>)>,
}

static CACHE: Mutex<Cache> = Mutex::new(Cache {
    weak: Vec::new(),
    recent: Vec::new(),
});

/// Peak bytes per grid point of making a box: generating a Mann box holds three f32
/// components plus a half spectrum in flight (docs/turbulence.md#performance); reading a
/// HAWC2 box holds its three f32 components.
const MANN_BYTES_PER_POINT: u64 = 16;
const FILE_BYTES_PER_POINT: u64 = 12;

/// Refuses a box of `n` points at `per_point` bytes each that the host has no memory for.
fn check_memory(n: [usize; 3], per_point: u64) -> Result<(), TurbulenceError> {
    let need = n.iter().fold(per_point, |p, &v| p.saturating_mul(v as u64));
    match crate::memory::available() {
        Some(limit) if need > limit => Err(TurbulenceError::OutOfMemory {
            n,
            need: crate::memory::format_bytes(need),
            available: crate::memory::format_bytes(limit),
        }),
        _ => Ok(()),
    }
}

fn shared(
    source: Source,
    make: impl FnOnce() -> Result<TurbulenceBox, TurbulenceError>,
) -> Result<Arc<TurbulenceBox>, TurbulenceError> {
    // The lock is held while a box is made, so that two threads asking for the same box make
    // it once (the other waits); a poisoned lock only means another thread panicked.
    let mut cache = CACHE.lock().unwrap_or_else(|p| p.into_inner());
    let found = cache
        .weak
        .iter()
        .find(|(s, _)| *s == source)
        .and_then(|(_, w)| w.upgrade());
    let b = match found {
        Some(b) => b,
        None => {
            let (n, per_point) = match &source {
                Source::Mann(p) => (p.n, MANN_BYTES_PER_POINT),
                Source::Hawc2 { n, .. } => (*n, FILE_BYTES_PER_POINT),
            };
            check_memory(n, per_point)?;
            let b = Arc::new(make()?);
            cache.weak.push((source.clone(), Arc::downgrade(&b)));
            b
        }
    };
    cache.recent.retain(|(s, _)| *s != source);
    cache.recent.push((source, Arc::clone(&b)));
    if cache.recent.len() > KEPT {
        cache.recent.remove(0);
    }
    cache.weak.retain(|(_, w)| w.strong_count() > 0);
    Ok(b)
}

/// The Mann box of `params`, generated at the first request and shared while in use; refused
/// before anything is allocated when the host has no memory for it.
pub fn shared_mann(params: &MannParams) -> Result<Arc<TurbulenceBox>, TurbulenceError> {
    shared(Source::Mann(params.clone()), || generate_mann(params))
}

/// The HAWC2 box at `base` + `u.turb`/`v.turb`/`w.turb` on grid `n` at `spacing` (periodic on
/// every axis), read at the first request and shared while in use (refused, like a Mann box,
/// when the host has no memory for it). A file changed on disk while a farm holds its box is
/// not read again.
pub fn shared_hawc2(
    base: &Path,
    n: [usize; 3],
    spacing: [f64; 3],
) -> Result<Arc<TurbulenceBox>, TurbulenceError> {
    let source = Source::Hawc2 {
        base: base.to_path_buf(),
        n,
        spacing,
    };
    shared(source, || {
        let names = super::hawc2::hawc2_file_names(&base.to_string_lossy());
        TurbulenceBox::read_hawc2(names, n, spacing, [Boundary::Repeat; 3])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_box_per_description_while_in_use() {
        let p = MannParams {
            n: [16, 8, 8],
            spacing: [4.0; 3],
            seed: 4242,
            ..MannParams::default()
        };
        let a = shared_mann(&p).unwrap();
        let b = shared_mann(&p).unwrap();
        assert!(Arc::ptr_eq(&a, &b));
        let other = shared_mann(&MannParams {
            seed: 4243,
            ..p.clone()
        })
        .unwrap();
        assert!(!Arc::ptr_eq(&a, &other));
        assert_eq!(*a, generate_mann(&p).unwrap());
        let weak = Arc::downgrade(&a);
        drop((a, b));
        // Kept alive as one of the most recent boxes...
        assert!(Arc::ptr_eq(
            &shared_mann(&p).unwrap(),
            &weak.upgrade().unwrap()
        ));
        // ...until KEPT other boxes have been asked for since.
        for k in 0..KEPT as u64 {
            shared_mann(&MannParams {
                seed: 5000 + k,
                ..p.clone()
            })
            .unwrap();
        }
        drop(other);
        assert!(weak.upgrade().is_none());
        let c = shared_mann(&p).unwrap();
        assert_eq!(*c, generate_mann(&p).unwrap());
    }

    #[test]
    fn a_box_larger_than_memory_is_refused_before_it_is_made() {
        // 2^40 points: far more memory than any host has (16 TiB at 16 bytes a point).
        let p = MannParams {
            n: [1 << 20, 1 << 10, 1 << 10],
            ..MannParams::default()
        };
        if crate::memory::available().is_some() {
            let e = shared_mann(&p).unwrap_err();
            assert!(matches!(e, TurbulenceError::OutOfMemory { .. }), "{e}");
            assert!(e.to_string().contains("16.0 TiB"), "{e}");
        }
    }

    #[test]
    fn a_missing_file_is_named_and_not_cached() {
        let base = Path::new("/nonexistent/windarena_box_");
        let e = shared_hawc2(base, [4, 4, 4], [1.0; 3]).unwrap_err();
        assert!(e.to_string().contains("windarena_box_u.turb"), "{e}");
        assert!(shared_hawc2(base, [4, 4, 4], [1.0; 3]).is_err());
    }
}
