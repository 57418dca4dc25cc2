//! Checkpoints of a run, and the restart from one.
//!
//! A checkpoint holds the case (as RON text), the model's snapshot
//! ([`crate::impact::ImpactSnapshot`] of an impact, [`coldspray_lagrange::SolidState`] of
//! a rod on a wall, [`crate::rz_impact::RzImpactSnapshot`] of an r–z impact) and the time
//! loop's record ([`LoopState`], [`RodLoopState`], [`RzLoopState`]): see
//! [`crate::run_state`]. The time loop writes them ([`crate::time_loop`]); the file layout,
//! its two alternating slots and the durable write are [`crate::checkpoint_file`]. This
//! module reads them back and rebuilds the run.

use std::fs;
use std::path::{Path, PathBuf};

pub use crate::checkpoint_file::{
    FILES, FORMAT_VERSION, Header, MAGIC, fnv1a, header, remove_stale_temporaries,
};
use crate::checkpoint_file::{err, save_bytes};
pub use crate::run_state::{Checkpoint, RunState};
use crate::run_state::{LoopState, RodLoopState};

use crate::case::Case;
use crate::error::DriverError;
use crate::impact_setup::ImpactRun;
use crate::run::Model;
use crate::rz_impact_run::{RzImpactRun, RzLoopState};

/// A run rebuilt from a checkpoint, ready to continue.
pub enum Resumed {
    /// An impact and its loop state.
    Impact(Box<ImpactRun>, LoopState),
    /// A rod on a wall and its loop state.
    Rod(Box<Model>, RodLoopState),
    /// An axisymmetric (r–z) impact and its loop state.
    RzImpact(Box<RzImpactRun>, RzLoopState),
}

impl Resumed {
    /// What the checkpoint holds, in words: "a 3D impact", "a rod on a wall" or "an
    /// axisymmetric (r–z) impact".
    pub fn kind(&self) -> &'static str {
        match self {
            Resumed::Impact(..) => "a 3D impact",
            Resumed::Rod(..) => "a rod on a wall",
            Resumed::RzImpact(..) => "an axisymmetric (r–z) impact",
        }
    }
}

/// The bytes of a checkpoint of `run` with loop state `st`.
pub fn encode(
    run: &ImpactRun,
    st: &LoopState,
    checkpoint_every: Option<f64>,
) -> Result<Vec<u8>, DriverError> {
    run.checkpoint_bytes(st, checkpoint_every)
}

/// The bytes of a checkpoint of a rod on a wall.
pub fn encode_rod(
    model: &Model,
    st: &RodLoopState,
    checkpoint_every: Option<f64>,
) -> Result<Vec<u8>, DriverError> {
    model.checkpoint_bytes(st, checkpoint_every)
}

/// The bytes of a checkpoint of an axisymmetric (r–z) impact.
pub fn encode_rz(
    run: &RzImpactRun,
    st: &RzLoopState,
    checkpoint_every: Option<f64>,
) -> Result<Vec<u8>, DriverError> {
    run.checkpoint_bytes(st, checkpoint_every)
}

/// Decode and check checkpoint bytes: magic, format, version, length and checksum.
pub fn decode(bytes: &[u8]) -> Result<(Header, Checkpoint), String> {
    crate::checkpoint_file::decode(bytes)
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

/// [`save`] for an axisymmetric (r–z) impact.
pub fn save_rz(
    dir: &Path,
    run: &RzImpactRun,
    st: &RzLoopState,
    checkpoint_every: Option<f64>,
) -> Result<PathBuf, DriverError> {
    save_bytes(dir, encode_rz(run, st, checkpoint_every)?)
}

/// Rebuild the run of a checkpoint from its case and pour the snapshot in; returns the run
/// with the loop state to continue from, and the checkpoint interval it was written with.
/// A snapshot that does not fit the model its case builds (another model or mesh) is
/// refused with the builder's or the restore's error.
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
        RunState::RzImpact { model, loop_state } => {
            let mut run = RzImpactRun::build(&case)?;
            run.model
                .restore(*model)
                .map_err(|e| DriverError::RzModel(Box::new(e)))?;
            Resumed::RzImpact(Box::new(run), loop_state)
        }
    };
    Ok((resumed, ck.checkpoint_every))
}

/// [`resume`] of an impact checkpoint.
pub fn resume_impact(ck: Checkpoint) -> Result<(ImpactRun, LoopState, Option<f64>), DriverError> {
    match resume(ck)? {
        (Resumed::Impact(run, st), every) => Ok((*run, st, every)),
        (other, _) => Err(err(
            Path::new("checkpoint"),
            format!("holds {}, not a 3D impact", other.kind()),
        )),
    }
}

/// [`resume`] of an axisymmetric (r–z) impact checkpoint.
pub fn resume_rz_impact(
    ck: Checkpoint,
) -> Result<(RzImpactRun, RzLoopState, Option<f64>), DriverError> {
    match resume(ck)? {
        (Resumed::RzImpact(run, st), every) => Ok((*run, st, every)),
        (other, _) => Err(err(
            Path::new("checkpoint"),
            format!("holds {}, not an axisymmetric (r–z) impact", other.kind()),
        )),
    }
}
