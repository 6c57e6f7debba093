//! The serialized FMU state: a versioned, checksummed byte format.
//!
//! Layout (little-endian): magic `RSFMI2ST` · format version u32 · checksum
//! u64 (FNV-1a of everything after it) · GUID (u64 length + bytes) · the
//! layer's [`Sim`] · the model's payload (u64 length + bytes).

use crate::bytes::{Reader, Writer};
use crate::guid::{FNV_OFFSET, fnv1a};
use crate::instance::{Sim, Snapshot};
use crate::machine::MachineState;
use crate::model::Model;
use crate::types::Status;

pub const MAGIC: &[u8; 8] = b"RSFMI2ST";
pub const FORMAT_VERSION: u32 = 1;
const HEADER: usize = 8 + 4 + 8;

fn status_from(x: u32) -> Option<Status> {
    [
        Status::OK,
        Status::Warning,
        Status::Discard,
        Status::Error,
        Status::Fatal,
        Status::Pending,
    ]
    .get(x as usize)
    .copied()
}

fn opt(w: &mut Writer, x: Option<f64>) {
    w.bool(x.is_some());
    w.f64(x.unwrap_or(0.0));
}

fn read_opt(r: &mut Reader) -> Result<Option<f64>, String> {
    let some = r.bool()?;
    let x = r.f64()?;
    Ok(some.then_some(x))
}

/// The layer's bookkeeping of a state must be one this layer can have
/// written: saved in a state where an FMU state can be got, with finite
/// time keeping and the stop time and tolerance the master may give.
/// (A checksum only proves the bytes are intact, not that they make sense.)
fn check_sim(s: &Sim) -> Result<(), String> {
    // The steps are synchronous (never StepInProgress, so never
    // StepCanceled) and a failed step is an Error (never StepFailed): a
    // state in one of those was not written by this layer.
    if matches!(
        s.state,
        MachineState::StepInProgress | MachineState::StepFailed | MachineState::StepCanceled
    ) {
        return Err(format!(
            "machine state {:?} is never entered by this FMU (its steps are synchronous)",
            s.state
        ));
    }
    // An FMU state can be saved in every state but Fatal (FMI 2.0 allows
    // fmi2GetFMUstate in all the others, FMI 3.0 in all).
    if s.state == MachineState::Fatal {
        return Err(format!(
            "machine state {:?} cannot have been saved",
            s.state
        ));
    }
    let times = [
        ("startTime", s.start_time),
        ("time", s.time),
        ("t_base", s.t_base),
        ("h_const", s.h_const),
        ("lastSuccessfulTime", s.last_successful_time),
    ];
    if let Some((name, x)) = times.iter().find(|(_, x)| !x.is_finite()) {
        return Err(format!("{name} = {x} is not finite"));
    }
    if s.h_const < 0.0 {
        return Err(format!("h_const = {} is negative", s.h_const));
    }
    // A run of equal steps is counted as t_base + n·h_const (Sim::advance):
    // a time that is not that point was not written by this layer, and the
    // next step of the same size would jump to the run's next point.
    let run_end = s.t_base + s.n_const as f64 * s.h_const;
    if s.n_const > 0 && run_end != s.time {
        return Err(format!(
            "time = {} but its run of steps ends at t_base + n_const·h_const = {} + {}·{} = {}: \
             they do not add up",
            s.time, s.t_base, s.n_const, s.h_const, run_end
        ));
    }
    if let Some(stop) = s
        .stop_time
        .filter(|&stop| !(stop.is_finite() && stop >= s.start_time))
    {
        return Err(format!("stopTime = {stop} is not finite and >= startTime"));
    }
    if let Some(tol) = s.tolerance.filter(|&tol| !(tol.is_finite() && tol > 0.0)) {
        return Err(format!("tolerance = {tol} is not finite and > 0"));
    }
    Ok(())
}

/// Serializes a snapshot for the FMU with this GUID.
pub fn serialize<M: Model>(guid: &str, snap: &Snapshot<M>) -> Vec<u8> {
    let mut body = Writer::default();
    body.bytes(guid.as_bytes());
    let s = &snap.sim;
    body.u32(s.state as u32);
    body.f64(s.start_time);
    opt(&mut body, s.stop_time);
    opt(&mut body, s.tolerance);
    body.f64s(&[s.time, s.t_base, s.h_const]);
    body.u64(s.n_const);
    body.f64(s.last_successful_time);
    body.u32(s.worst as u32);
    let mut model = Writer::default();
    crate::model::save(&snap.model, &mut model);
    body.bytes(&model.buf);

    let mut out = Vec::with_capacity(HEADER + body.buf.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&fnv1a(FNV_OFFSET, &body.buf).to_le_bytes());
    out.extend_from_slice(&body.buf);
    out
}

/// Reads a snapshot back, refusing anything that is not a complete, intact
/// state of the FMU with this GUID.
pub fn deserialize<M: Model>(guid: &str, data: &[u8]) -> Result<Snapshot<M>, String> {
    if data.len() < HEADER {
        return Err(format!(
            "{} bytes is too short for an FMU state (header alone is {HEADER})",
            data.len()
        ));
    }
    if &data[..8] != MAGIC {
        return Err("not a serialized FMU state of this FMU (bad magic)".into());
    }
    let mut r = Reader::new(&data[8..HEADER]);
    let version = r.u32()?;
    if version != FORMAT_VERSION {
        return Err(format!(
            "state format version {version}; this FMU reads version {FORMAT_VERSION}"
        ));
    }
    let sum = r.u64()?;
    let body = &data[HEADER..];
    if fnv1a(FNV_OFFSET, body) != sum {
        return Err("checksum mismatch: the state is truncated or corrupted".into());
    }
    let mut r = Reader::new(body);
    let their = r.bytes()?;
    if their != guid.as_bytes() {
        return Err(format!(
            "state of another FMU (GUID {}, this FMU is {guid})",
            String::from_utf8_lossy(their)
        ));
    }
    let state = r.u32()?;
    let state = MachineState::from_u32(state).ok_or(format!("invalid machine state {state}"))?;
    let start_time = r.f64()?;
    let stop_time = read_opt(&mut r)?;
    let tolerance = read_opt(&mut r)?;
    let [time, t_base, h_const] = r.f64s()?;
    let n_const = r.u64()?;
    let last_successful_time = r.f64()?;
    let worst = r.u32()?;
    let worst = status_from(worst).ok_or(format!("invalid status {worst}"))?;
    let sim = Sim {
        state,
        start_time,
        stop_time,
        tolerance,
        time,
        t_base,
        h_const,
        n_const,
        last_successful_time,
        worst,
    };
    check_sim(&sim)?;
    let payload = r.bytes()?;
    r.finish()?;
    let mut model = M::blank();
    let mut mr = Reader::new(payload);
    crate::model::load(&mut model, &mut mr).map_err(|e| format!("model state: {e}"))?;
    mr.finish().map_err(|e| format!("model state: {e}"))?;
    Ok(Snapshot { sim, model })
}
