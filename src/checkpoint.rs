//! Checkpoints of an impact run, and the restart from one.
//!
//! A checkpoint holds the case (as RON text), the model's snapshot
//! ([`crate::impact::ImpactSnapshot`] of an impact, [`SolidState`] of a rod on a wall) and
//! the time loop's accumulators ([`crate::impact_run::LoopState`], [`RodLoopState`]). The model is rebuilt from the case and the snapshot
//! poured in, so that the run goes on bit for bit as if it had never stopped (with the same
//! thread count or not: the solvers do not depend on it).
//!
//! # File format
//!
//! ```text
//! magic        8 bytes   "CSPRAYCK"
//! format       u32 LE    FORMAT_VERSION
//! version      u16 LE length + UTF-8, the coldspray version that wrote it
//! cycle        u64 LE    steps done
//! time         f64 LE    simulated time (s)
//! length       u64 LE    payload bytes
//! checksum     u64 LE    FNV-1a (64 bit) of the payload
//! payload      postcard encoding of the case text, snapshot and loop state
//! ```
//!
//! Two files alternate in the output folder, `checkpoint_A.bin` and `checkpoint_B.bin`: a
//! new checkpoint replaces the older of the two, written to a temporary name, flushed to
//! disk and renamed, so that a run killed at any moment leaves at least one whole
//! checkpoint. The newest valid one is chosen by its cycle; a damaged one is skipped.

use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::case::Case;
use crate::error::DriverError;
use crate::impact::ImpactSnapshot;
use crate::impact_run::{ImpactRun, LoopState};
use crate::run::{Model, RodLoopState};
use coldspray_lagrange::SolidState;

/// First bytes of every checkpoint file.
pub const MAGIC: &[u8; 8] = b"CSPRAYCK";

/// Version of the layout; a file of another version is refused. 2: the substrate's cells
/// carry their tensile-failure flags, and the case its substrate numerics. 3: the model
/// carries the history of its multi-rate stepping (the substrate's previous velocities,
/// the impulses in flight) and the coupling step its stable steps.
pub const FORMAT_VERSION: u32 = 3;

/// The two alternating checkpoint files of an output folder.
pub const FILES: [&str; 2] = ["checkpoint_A.bin", "checkpoint_B.bin"];

/// What a checkpoint holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// The case, as RON text.
    pub case_ron: String,
    /// The model's evolving state and the loop's accumulators.
    pub state: RunState,
    /// Checkpoint interval of the run that wrote it (s), reused on restart.
    pub checkpoint_every: Option<f64>,
}

/// The evolving state of a run of either kind.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum RunState {
    /// The coupled impact on the substrate.
    Impact {
        /// The model's snapshot.
        model: Box<ImpactSnapshot>,
        /// The time loop's accumulators.
        loop_state: LoopState,
    },
    /// A Lagrangian body on a rigid wall (the Taylor rod).
    Rod {
        /// The body's snapshot.
        solid: Box<SolidState>,
        /// The time loop's accumulators.
        loop_state: RodLoopState,
    },
}

/// A run rebuilt from a checkpoint, ready to continue.
pub enum Resumed {
    /// An impact and its loop state.
    Impact(Box<ImpactRun>, LoopState),
    /// A rod on a wall and its loop state.
    Rod(Box<Model>, RodLoopState),
}

/// The fixed part of a checkpoint file.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// Format version.
    pub format: u32,
    /// coldspray version that wrote it.
    pub version: String,
    /// Steps done.
    pub cycle: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Payload length (bytes).
    pub length: u64,
    /// FNV-1a of the payload.
    pub checksum: u64,
}

/// FNV-1a, 64 bit: a checksum that catches truncated and damaged payloads.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn err(path: &Path, message: impl Into<String>) -> DriverError {
    DriverError::Checkpoint {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// The bytes of a checkpoint of `run` with loop state `st`.
pub fn encode(
    run: &ImpactRun,
    st: &LoopState,
    checkpoint_every: Option<f64>,
) -> Result<Vec<u8>, DriverError> {
    let model = run.model.state().map_err(DriverError::ImpactSetup)?;
    let (cycle, time) = (model.cycle, model.time);
    let ck = Checkpoint {
        case_ron: run.case.to_ron(),
        state: RunState::Impact {
            model: Box::new(model),
            loop_state: st.clone(),
        },
        checkpoint_every,
    };
    encode_checkpoint(&ck, cycle, time)
}

/// The bytes of a checkpoint of a rod on a wall.
pub fn encode_rod(
    model: &Model,
    st: &RodLoopState,
    checkpoint_every: Option<f64>,
) -> Result<Vec<u8>, DriverError> {
    let solid = model.solid.state();
    let (cycle, time) = (solid.cycle, solid.time);
    let ck = Checkpoint {
        case_ron: model.case.to_ron(),
        state: RunState::Rod {
            solid: Box::new(solid),
            loop_state: st.clone(),
        },
        checkpoint_every,
    };
    encode_checkpoint(&ck, cycle, time)
}

fn encode_checkpoint(ck: &Checkpoint, cycle: u64, time: f64) -> Result<Vec<u8>, DriverError> {
    let payload =
        postcard::to_stdvec(ck).map_err(|e| err(Path::new("checkpoint"), e.to_string()))?;
    let version = env!("CARGO_PKG_VERSION").as_bytes();
    let mut out = Vec::with_capacity(payload.len() + 64);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(version.len() as u16).to_le_bytes());
    out.extend_from_slice(version);
    out.extend_from_slice(&cycle.to_le_bytes());
    out.extend_from_slice(&time.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    Ok(out)
}

/// Read the header of checkpoint bytes; returns it and the offset of the payload.
pub fn header(bytes: &[u8]) -> Result<(Header, usize), String> {
    let mut at = 0usize;
    let mut take = |n: usize| -> Result<&[u8], String> {
        let s = bytes
            .get(at..at + n)
            .ok_or_else(|| format!("truncated header ({} bytes)", bytes.len()))?;
        at += n;
        Ok(s)
    };
    if take(8)? != MAGIC {
        return Err("not a coldspray checkpoint (wrong magic bytes)".into());
    }
    let u32le = |s: &[u8]| u32::from_le_bytes(s.try_into().unwrap_or_default());
    let u64le = |s: &[u8]| u64::from_le_bytes(s.try_into().unwrap_or_default());
    let format = u32le(take(4)?);
    if format != FORMAT_VERSION {
        return Err(format!(
            "format version {format}, this coldspray reads version {FORMAT_VERSION}"
        ));
    }
    let vlen = u16::from_le_bytes(take(2)?.try_into().unwrap_or_default()) as usize;
    let version = String::from_utf8_lossy(take(vlen)?).into_owned();
    let cycle = u64le(take(8)?);
    let time = f64::from_bits(u64le(take(8)?));
    let length = u64le(take(8)?);
    let checksum = u64le(take(8)?);
    Ok((
        Header {
            format,
            version,
            cycle,
            time,
            length,
            checksum,
        },
        at,
    ))
}

/// Decode and check checkpoint bytes: magic, format, version, length and checksum.
pub fn decode(bytes: &[u8]) -> Result<(Header, Checkpoint), String> {
    let (h, at) = header(bytes)?;
    let payload = &bytes[at..];
    if payload.len() as u64 != h.length {
        return Err(format!(
            "payload is {} bytes, the header says {} (the file is incomplete)",
            payload.len(),
            h.length
        ));
    }
    if fnv1a(payload) != h.checksum {
        return Err("checksum mismatch (the file is damaged)".into());
    }
    if h.version != env!("CARGO_PKG_VERSION") {
        return Err(format!(
            "written by coldspray {}, this is {}: restart with that version",
            h.version,
            env!("CARGO_PKG_VERSION")
        ));
    }
    let ck: Checkpoint = postcard::from_bytes(payload).map_err(|e| format!("payload: {e}"))?;
    Ok((h, ck))
}

/// Read and check one checkpoint file.
pub fn read(path: &Path) -> Result<(Header, Checkpoint), DriverError> {
    let bytes = fs::read(path).map_err(|e| err(path, e.to_string()))?;
    decode(&bytes).map_err(|m| err(path, m))
}

/// The newest valid checkpoint of an output folder, falling back to the older one when the
/// newest is damaged; the error lists why each file was refused.
pub fn read_latest(dir: &Path) -> Result<(PathBuf, Header, Checkpoint), DriverError> {
    let mut best: Option<(PathBuf, Header, Checkpoint)> = None;
    let mut refused = Vec::new();
    for name in FILES {
        let path = dir.join(name);
        if !path.exists() {
            refused.push(format!("{name}: missing"));
            continue;
        }
        match read(&path) {
            Ok((h, ck)) => {
                if best.as_ref().is_none_or(|(_, b, _)| h.cycle > b.cycle) {
                    best = Some((path, h, ck));
                }
            }
            Err(e) => {
                tracing::warn!("{e}; trying the other checkpoint");
                refused.push(format!("{name}: {e}"));
            }
        }
    }
    best.ok_or_else(|| {
        err(
            dir,
            format!("no usable checkpoint ({})", refused.join("; ")),
        )
    })
}

/// The file the next checkpoint goes to: the one that is missing, unreadable or older.
fn next_slot(dir: &Path) -> PathBuf {
    let cycle = |name: &str| -> Option<u64> {
        let mut f = fs::File::open(dir.join(name)).ok()?;
        let mut buf = vec![0u8; 512];
        let n = std::io::Read::read(&mut f, &mut buf).ok()?;
        header(&buf[..n]).ok().map(|(h, _)| h.cycle)
    };
    match (cycle(FILES[0]), cycle(FILES[1])) {
        (Some(a), Some(b)) if a > b => dir.join(FILES[1]),
        (Some(_), None) => dir.join(FILES[1]),
        _ => dir.join(FILES[0]),
    }
}

/// Write a checkpoint of `run` into `dir`, replacing the older of the two files; returns
/// the file written.
pub fn save(
    dir: &Path,
    run: &ImpactRun,
    st: &LoopState,
    checkpoint_every: Option<f64>,
) -> Result<PathBuf, DriverError> {
    save_bytes(dir, encode(run, st, checkpoint_every)?)
}

/// [`save`] for a rod on a wall.
pub fn save_rod(
    dir: &Path,
    model: &Model,
    st: &RodLoopState,
    checkpoint_every: Option<f64>,
) -> Result<PathBuf, DriverError> {
    save_bytes(dir, encode_rod(model, st, checkpoint_every)?)
}

fn save_bytes(dir: &Path, bytes: Vec<u8>) -> Result<PathBuf, DriverError> {
    let started = Instant::now();
    let path = next_slot(dir);
    write_durable(&path, &bytes)?;
    tracing::debug!(
        file = %path.display(),
        bytes = bytes.len(),
        ms = started.elapsed().as_secs_f64() * 1e3,
        "checkpoint written"
    );
    Ok(path)
}

/// Write to a temporary name in the same folder, flush it to disk, rename it into place
/// and flush the folder, so that the file is either the old one or the whole new one.
fn write_durable(path: &Path, bytes: &[u8]) -> Result<(), DriverError> {
    let io = |source| DriverError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".tmp{}", std::process::id()));
    let tmp = path.with_file_name(name);
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)?;
        if let Some(parent) = path.parent() {
            // Make the rename itself durable (not possible on every platform).
            if let Ok(d) = fs::File::open(parent) {
                let _ = d.sync_all();
            }
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result.map_err(io)
}

/// Remove the temporaries of checkpoint writes that a killed run left in `dir`
/// (`checkpoint_A.bin.tmp<pid>`); returns how many were removed.
pub fn remove_stale_temporaries(dir: &Path) -> usize {
    let Ok(entries) = fs::read_dir(dir) else {
        return 0;
    };
    let own = format!(".tmp{}", std::process::id());
    let mut removed = 0;
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let stale = FILES.iter().any(|f| {
            name.strip_prefix(f)
                .and_then(|rest| rest.strip_prefix(".tmp"))
                .is_some_and(|pid| !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()))
        }) && !name.ends_with(&own);
        if stale && fs::remove_file(entry.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// Rebuild the run of a checkpoint from its case and pour the snapshot in; returns the run
/// with the loop state to continue from, and the checkpoint interval it was written with.
pub fn resume(ck: Checkpoint) -> Result<(Resumed, Option<f64>), DriverError> {
    let case = Case::from_ron(&ck.case_ron, "checkpoint case")?;
    let resumed = match ck.state {
        RunState::Impact { model, loop_state } => {
            let mut run = ImpactRun::build(&case)?;
            run.model
                .restore(*model)
                .map_err(DriverError::ImpactSetup)?;
            Resumed::Impact(Box::new(run), loop_state)
        }
        RunState::Rod { solid, loop_state } => {
            let mut model = Model::build(&case)?;
            model.solid.restore(*solid).map_err(DriverError::Setup)?;
            Resumed::Rod(Box::new(model), loop_state)
        }
    };
    Ok((resumed, ck.checkpoint_every))
}

/// [`resume`] of an impact checkpoint.
pub fn resume_impact(ck: Checkpoint) -> Result<(ImpactRun, LoopState, Option<f64>), DriverError> {
    match resume(ck)? {
        (Resumed::Impact(run, st), every) => Ok((*run, st, every)),
        (Resumed::Rod(..), _) => Err(err(
            Path::new("checkpoint"),
            "holds a rod on a wall, not an impact",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_reference_values() {
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn only_stale_checkpoint_temporaries_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        let own = format!("checkpoint_B.bin.tmp{}", std::process::id());
        for name in [
            "checkpoint_A.bin.tmp1",
            "checkpoint_A.bin",
            "notes.tmp1",
            own.as_str(),
        ] {
            fs::write(dir.path().join(name), b"x").unwrap();
        }
        assert_eq!(remove_stale_temporaries(dir.path()), 1);
        assert!(!dir.path().join("checkpoint_A.bin.tmp1").exists());
        for kept in ["checkpoint_A.bin", "notes.tmp1", own.as_str()] {
            assert!(dir.path().join(kept).exists(), "{kept}");
        }
    }

    #[test]
    fn damaged_headers_are_refused_with_a_reason() {
        assert!(header(b"CSPRAY").unwrap_err().contains("truncated"));
        assert!(header(b"NOTACKPTxxxxxxxx").unwrap_err().contains("magic"));
        let mut b = MAGIC.to_vec();
        b.extend_from_slice(&7u32.to_le_bytes());
        assert!(header(&b).unwrap_err().contains("format version 7"));
    }
}
