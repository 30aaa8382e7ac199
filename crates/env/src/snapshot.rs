//! Exact snapshots of an environment for resuming training from a checkpoint.
//!
//! The DWM state is large and deterministic, so a snapshot does not store it: it stores the
//! random streams as they were at the start of the running episode and the actions taken
//! since, and restoring replays the episode (at most `episode_steps` steps, a fraction of a
//! second). The replayed episode is bit-identical because every part of a step — the DWM, the
//! error models and frozen policies — is a deterministic function of these.

pub use gym::RngState;

/// What an environment needs to be put back exactly where it was.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvSnapshot {
    /// 0 not reset, 1 running, 2 episode over.
    pub phase: u8,
    /// The inflow stream: at the start of the episode (or now, if not reset).
    pub inflow_rng: RngState,
    /// The noise stream, likewise.
    pub noise_rng: RngState,
    /// The protagonist's actions since the reset.
    pub actions: Vec<Vec<f32>>,
    /// The adversary's actions since the reset (two-player game only; else empty).
    pub adversary_actions: Vec<Vec<f32>>,
}

const MAGIC: &[u8; 8] = b"WAENV001";

impl EnvSnapshot {
    /// A compact little-endian encoding.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut b = Vec::with_capacity(128 + 12 * self.actions.len());
        b.extend_from_slice(MAGIC);
        b.push(self.phase);
        for r in [self.inflow_rng, self.noise_rng] {
            b.extend_from_slice(&r.seed);
            b.extend_from_slice(&r.stream.to_le_bytes());
            b.extend_from_slice(&r.word_pos.to_le_bytes());
        }
        for list in [&self.actions, &self.adversary_actions] {
            b.extend_from_slice(&(list.len() as u32).to_le_bytes());
            for a in list {
                b.extend_from_slice(&(a.len() as u32).to_le_bytes());
                for v in a {
                    b.extend_from_slice(&v.to_le_bytes());
                }
            }
        }
        b
    }

    /// Decode [`EnvSnapshot::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, String> {
        let mut r = Reader { b: bytes, at: 0 };
        if r.take(8)? != MAGIC {
            return Err("not a windarena env snapshot (bad magic)".into());
        }
        let phase = r.take(1)?[0];
        if phase > 2 {
            return Err(format!("bad phase {phase}"));
        }
        let mut rng = || -> Result<RngState, String> {
            Ok(RngState {
                seed: r.take(32)?.try_into().expect("32 bytes"),
                stream: u64::from_le_bytes(r.take(8)?.try_into().expect("8 bytes")),
                word_pos: u128::from_le_bytes(r.take(16)?.try_into().expect("16 bytes")),
            })
        };
        let (inflow_rng, noise_rng) = (rng()?, rng()?);
        let mut lists = [Vec::new(), Vec::new()];
        for list in &mut lists {
            let n = r.u32()?;
            for _ in 0..n {
                let len = r.u32()?;
                let a = (0..len)
                    .map(|_| Ok(f32::from_le_bytes(r.take(4)?.try_into().expect("4 bytes"))))
                    .collect::<Result<Vec<f32>, String>>()?;
                list.push(a);
            }
        }
        if r.at != bytes.len() {
            return Err("trailing bytes after the snapshot".into());
        }
        let [actions, adversary_actions] = lists;
        Ok(Self {
            phase,
            inflow_rng,
            noise_rng,
            actions,
            adversary_actions,
        })
    }
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        let end = self.at + n;
        if end > self.b.len() {
            return Err("truncated env snapshot".into());
        }
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u32(&mut self) -> Result<u32, String> {
        let v = u32::from_le_bytes(self.take(4)?.try_into().expect("4 bytes"));
        if v as usize > self.b.len() {
            return Err("corrupt length in env snapshot".into());
        }
        Ok(v)
    }
}
