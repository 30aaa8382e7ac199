//! HAWC2 binary turbulence boxes (docs/turbulence.md#hawc2-box-files): one file per
//! component, little-endian `f32`, no header or record markers, exactly nx·ny·nz values in C
//! order of shape (nx, ny, nz), z fastest. The files carry neither the grid nor the spacing;
//! the caller passes them.

use super::field::{Boundary, TurbulenceBox};
use super::{grid_len, TurbulenceError};
use std::fs::File;
use std::io::{BufWriter, Read, Write};
use std::path::Path;

/// hipersim's file names for a box written with `to_hawc2(basename=…)`: basename + "u.turb",
/// "v.turb", "w.turb".
pub fn hawc2_file_names(basename: &str) -> [String; 3] {
    ['u', 'v', 'w'].map(|c| format!("{basename}{c}.turb"))
}

impl TurbulenceBox {
    /// Reads a box from its u, v, w files. Each must hold exactly nx·ny·nz·4 bytes.
    pub fn read_hawc2<P: AsRef<Path>>(
        paths: [P; 3],
        n: [usize; 3],
        spacing: [f64; 3],
        bounds: [Boundary; 3],
    ) -> Result<Self, TurbulenceError> {
        let len = grid_len(n)?;
        let mut uvw: [Vec<f32>; 3] = Default::default();
        for (out, path) in uvw.iter_mut().zip(paths) {
            *out = read_component(path.as_ref(), n, len)?;
        }
        TurbulenceBox::new(n, spacing, bounds, uvw)
    }

    /// Writes the u, v, w files (created or truncated). A box read back with the same grid
    /// is bit-identical.
    pub fn write_hawc2<P: AsRef<Path>>(&self, paths: [P; 3]) -> Result<(), TurbulenceError> {
        for (c, path) in paths.iter().enumerate() {
            let path = path.as_ref();
            let io = |source| TurbulenceError::Io {
                action: "write",
                path: path.to_path_buf(),
                source,
            };
            let file = File::create(path).map_err(io)?;
            let mut w = BufWriter::with_capacity(1 << 16, file);
            for v in self.component(c) {
                w.write_all(&v.to_le_bytes()).map_err(io)?;
            }
            w.flush().map_err(io)?;
        }
        Ok(())
    }
}

fn read_component(path: &Path, n: [usize; 3], len: usize) -> Result<Vec<f32>, TurbulenceError> {
    let io = |action| {
        move |source| TurbulenceError::Io {
            action,
            path: path.to_path_buf(),
            source,
        }
    };
    let mut file = File::open(path).map_err(io("open"))?;
    let bytes = file.metadata().map_err(io("read"))?.len();
    let expected = len as u64 * 4;
    if bytes != expected {
        return Err(TurbulenceError::FileSize {
            path: path.to_path_buf(),
            bytes,
            n,
            expected,
        });
    }
    let mut out = Vec::with_capacity(len);
    let mut buf = vec![0u8; 1 << 16];
    let mut left = len * 4;
    while left > 0 {
        let chunk = &mut buf[..left.min(1 << 16)];
        file.read_exact(chunk).map_err(io("read"))?;
        out.extend(
            chunk
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        );
        left -= chunk.len();
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("windarena-hawc2-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[test]
    fn layout_is_little_endian_c_order() {
        let n = [2, 3, 4];
        let u: Vec<f32> = (0..24).map(|i| i as f32 + 0.25).collect();
        let b = TurbulenceBox::new(
            n,
            [1.0; 3],
            [Boundary::Repeat; 3],
            [u.clone(), u.clone(), u],
        )
        .unwrap();
        let p = [tmp("lu.turb"), tmp("lv.turb"), tmp("lw.turb")];
        b.write_hawc2([&p[0], &p[1], &p[2]]).unwrap();
        let bytes = std::fs::read(&p[0]).unwrap();
        assert_eq!(bytes.len(), 96);
        // value (i, j, k) = (1, 2, 3) is number (1·3 + 2)·4 + 3 = 23
        assert_eq!(&bytes[23 * 4..24 * 4], &23.25f32.to_le_bytes());
        assert_eq!(b.sample(1.0, 2.0, 3.0)[0], 23.25);
    }

    #[test]
    fn errors_name_the_file() {
        let n = [2, 2, 2];
        let good = tmp("good.turb");
        std::fs::write(&good, [0u8; 32]).unwrap();
        let short = tmp("short.turb");
        std::fs::write(&short, [0u8; 28]).unwrap();
        let missing = tmp("missing.turb");
        let e =
            TurbulenceBox::read_hawc2([&good, &short, &good], n, [1.0; 3], [Boundary::Repeat; 3])
                .unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("short.turb") && msg.contains("28 bytes") && msg.contains("32"),
            "{msg}"
        );
        let e =
            TurbulenceBox::read_hawc2([&good, &good, &missing], n, [1.0; 3], [Boundary::Repeat; 3])
                .unwrap_err();
        assert!(e.to_string().contains("missing.turb"), "{e}");
        assert_eq!(
            hawc2_file_names("box_"),
            ["box_u.turb", "box_v.turb", "box_w.turb"]
        );
    }
}
