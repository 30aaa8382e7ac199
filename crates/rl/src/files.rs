//! File helpers every crate above uses: the one atomic write and the one content hash.

use std::hash::Hasher;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Write `bytes` to `path` atomically: a temporary file in the same directory, fsync, rename.
/// A reader (or a crash) sees the old file or the new one, never half of one. Each call has its
/// own temporary file, so threads writing the same path at once do not collide.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    static CALLS: AtomicU64 = AtomicU64::new(0);
    let call = CALLS.fetch_add(1, Ordering::Relaxed);
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".tmp{}.{call}", std::process::id()));
    let tmp = PathBuf::from(tmp);
    let written = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })();
    if let Err(e) = written.and_then(|()| std::fs::rename(&tmp, path)) {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    Ok(())
}

/// A content hash: FNV-1a 64 (the `fnv` crate) over the byte chunks in order, as 16 hex digits.
/// Used to fingerprint files and settings (not for security).
pub fn content_hash<'a>(chunks: impl IntoIterator<Item = &'a [u8]>) -> String {
    let mut h = fnv::FnvHasher::default();
    for c in chunks {
        h.write(c);
    }
    format!("{:016x}", h.finish())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn content_hash_is_fnv1a64_of_the_concatenation() {
        // Published FNV-1a 64 test vectors.
        assert_eq!(content_hash([&b""[..]]), "cbf29ce484222325");
        assert_eq!(content_hash([&b"a"[..]]), "af63dc4c8601ec8c");
        assert_eq!(content_hash([&b"foobar"[..]]), "85944171f73967e8");
        assert_eq!(content_hash([&b"foo"[..], &b"bar"[..]]), "85944171f73967e8");
    }

    #[test]
    fn write_atomic_replaces_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("rl-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("x.json");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        // Threads writing the same file at once: it ends whole, as one of them wrote it.
        std::thread::scope(|s| {
            for k in 0..8u8 {
                let p = &p;
                s.spawn(move || write_atomic(p, &[k; 4096]).unwrap());
            }
        });
        let last = std::fs::read(&p).unwrap();
        assert!(last.len() == 4096 && last.iter().all(|&b| b == last[0]));
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        let missing = dir.join("no-such-dir").join("y");
        assert!(write_atomic(&missing, b"z").is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
