//! The status every FMI function returns, shared by both fronts: FMI 2.0's
//! `fmi2Status` and FMI 3.0's `fmi3Status` have the same codes (FMI 3.0 has
//! no `Pending`, which this layer never returns).

/// A call's status, ordered by severity, so `max` gives the worse of two.
/// `repr(C)`: it crosses the ABI as the front's status type.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Status {
    /// `fmi2OK` / `fmi3OK`: the call succeeded.
    OK = 0,
    /// `fmi2Warning` / `fmi3Warning`: the call succeeded, and logged
    /// something the master should look at.
    Warning = 1,
    /// `fmi2Discard` / `fmi3Discard`: the result is not valid (e.g. a step
    /// that could not be completed); the instance can go on, from its last
    /// good point.
    Discard = 2,
    /// `fmi2Error` / `fmi3Error`: the call failed; the instance can only be
    /// reset, freed, or set to a saved FMU state.
    Error = 3,
    /// `fmi2Fatal` / `fmi3Fatal`: the model's computations are broken beyond
    /// repair, for every instance.
    Fatal = 4,
    /// FMI 2.0 only (asynchronous steps); never returned by this layer.
    Pending = 5,
}

impl Status {
    /// Decodes a code written into a serialized state.
    pub fn from_u32(x: u32) -> Option<Status> {
        use Status::*;
        [OK, Warning, Discard, Error, Fatal, Pending]
            .get(x as usize)
            .copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_order_is_severity() {
        assert!(Status::Error > Status::Warning);
        assert_eq!(Status::OK.max(Status::Discard), Status::Discard);
    }

    #[test]
    fn codes_are_the_standards() {
        for (i, s) in [
            Status::OK,
            Status::Warning,
            Status::Discard,
            Status::Error,
            Status::Fatal,
        ]
        .iter()
        .enumerate()
        {
            assert_eq!(*s as u32, i as u32);
            assert_eq!(Status::from_u32(i as u32), Some(*s));
        }
        assert_eq!(Status::from_u32(6), None);
    }
}
