//! The states of an instance, shared by both fronts, and what a front's
//! function list tells the boundary ([`Call`]). Each front writes its
//! standard's call-sequence rules as data over these states:
//! `fmi2::machine` and `fmi3::machine`.

/// An enum with `ALL`, its variants in declaration order (so a variant's
/// code, `v as u32`, is its position in `ALL`), from one list.
#[macro_export]
#[doc(hidden)]
macro_rules! listed_enum {
    ($(#[$meta:meta])* $vis:vis enum $name:ident { $($variant:ident,)+ }) => {
        $(#[$meta])*
        $vis enum $name {
            $($variant,)+
        }

        impl $name {
            /// Every variant, in declaration order.
            #[allow(dead_code)]
            pub const ALL: &'static [$name] = &[$($name::$variant,)+];
        }
    };
}

listed_enum! {
    /// The states of an instance (after instantiation). `Instantiated`,
    /// `InitializationMode`, `Terminated`, `Error` and `Fatal` are shared; the
    /// `Step*` states are Co-Simulation's, `EventMode` and `ContinuousTimeMode`
    /// Model Exchange's. The codes (positions) are written into serialized
    /// states, so new states go at the end.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum MachineState {
        Instantiated,
        InitializationMode,
        StepComplete,
        StepInProgress,
        StepFailed,
        StepCanceled,
        Terminated,
        Error,
        Fatal,
        EventMode,
        ContinuousTimeMode,
    }
}

impl MachineState {
    pub const fn bit(self) -> u16 {
        1 << self as u16
    }

    /// Decodes the value written into a serialized state.
    pub fn from_u32(x: u32) -> Option<Self> {
        Self::ALL.get(x as usize).copied()
    }
}

/// Which interface a function belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    /// Both interfaces (instantiation, get/set, FMU state, …).
    Both,
    /// Co-Simulation only (e.g. fmi2DoStep, fmi3EnterStepMode).
    CoSimulation,
    /// Model Exchange only (e.g. fmi2SetTime, fmi3GetContinuousStates).
    ModelExchange,
}

impl MachineState {
    /// Whether an instance of `interface` can be in this state.
    pub fn belongs_to(self, interface: Interface) -> bool {
        use MachineState::*;
        match self {
            StepComplete | StepInProgress | StepFailed | StepCanceled => {
                interface != Interface::ModelExchange
            }
            EventMode | ContinuousTimeMode => interface != Interface::CoSimulation,
            _ => true,
        }
    }
}

use MachineState as S;

pub(crate) const INST: u16 = S::Instantiated.bit();
pub(crate) const INIT: u16 = S::InitializationMode.bit();
pub(crate) const DONE: u16 = S::StepComplete.bit();
pub(crate) const BUSY: u16 = S::StepInProgress.bit();
pub(crate) const FAIL: u16 = S::StepFailed.bit();
pub(crate) const CANC: u16 = S::StepCanceled.bit();
pub(crate) const TERM: u16 = S::Terminated.bit();
pub(crate) const ERR: u16 = S::Error.bit();
pub(crate) const FATAL: u16 = S::Fatal.bit();
pub(crate) const EVENT: u16 = S::EventMode.bit();
pub(crate) const CONT: u16 = S::ContinuousTimeMode.bit();

/// The FMI version an instance was made by (which front instantiated it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Version {
    Fmi2,
    Fmi3,
}

impl MachineState {
    /// The state's name in the standard of `version`: FMI 3.0 calls the
    /// state between steps Step Mode, and FMI 2.0 stepComplete.
    pub fn name(self, version: Version) -> &'static str {
        use MachineState::*;
        match (self, version) {
            (StepComplete, Version::Fmi3) => "StepMode",
            (Instantiated, _) => "Instantiated",
            (InitializationMode, _) => "InitializationMode",
            (StepComplete, _) => "StepComplete",
            (StepInProgress, _) => "StepInProgress",
            (StepFailed, _) => "StepFailed",
            (StepCanceled, _) => "StepCanceled",
            (Terminated, _) => "Terminated",
            (Error, _) => "Error",
            (Fatal, _) => "Fatal",
            (EventMode, _) => "EventMode",
            (ContinuousTimeMode, _) => "ContinuousTimeMode",
        }
    }
}

/// A front's function list, as the boundary ([`crate::instance::with_instance`])
/// reads it.
pub trait Call: Copy {
    /// The front's standard.
    const VERSION: Version;
    /// The C name, for log messages.
    fn name(self) -> &'static str;
    /// The interface the function belongs to.
    fn interface(self) -> Interface;
    /// Whether the function may be called in `state`.
    fn allowed_in(self, state: MachineState) -> bool;
    /// Where the standard gives the call-sequence rules of `interface`.
    fn rules(interface: Interface) -> &'static str;
}

/// A front's [`Call`] from its `Func`'s `name`, `interface` and `mask`,
/// with `Func::allowed_in`, and where its standard gives the rules of
/// Model Exchange (`me`) and Co-Simulation (`cs`).
macro_rules! front_call {
    ($func:ident, $version:expr, me: $me:literal, cs: $cs:literal) => {
        impl $func {
            /// Whether the function may be called in `state`.
            pub const fn allowed_in(self, state: MachineState) -> bool {
                self.mask() & state.bit() != 0
            }
        }

        impl $crate::machine::Call for $func {
            const VERSION: $crate::machine::Version = $version;
            fn name(self) -> &'static str {
                $func::name(self)
            }
            fn interface(self) -> Interface {
                $func::interface(self)
            }
            fn allowed_in(self, state: MachineState) -> bool {
                $func::allowed_in(self, state)
            }
            fn rules(interface: Interface) -> &'static str {
                match interface {
                    Interface::ModelExchange => $me,
                    _ => $cs,
                }
            }
        }
    };
}
pub(crate) use front_call;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{fmi2, fmi3};

    /// The functions of a front's list that may be called in `state`.
    fn allowed<F: Call>(all: &[F], state: MachineState) -> Vec<F> {
        all.iter()
            .copied()
            .filter(|f| f.allowed_in(state))
            .collect()
    }

    #[test]
    fn after_fatal_only_free() {
        let fatal = MachineState::Fatal;
        let free2 = fmi2::machine::Func::FreeInstance;
        assert_eq!(allowed(fmi2::machine::Func::ALL, fatal), vec![free2]);
        let free3 = fmi3::machine::Func::FreeInstance;
        assert_eq!(allowed(fmi3::machine::Func::ALL, fatal), vec![free3]);
    }
}
