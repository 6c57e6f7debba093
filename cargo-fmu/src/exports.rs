//! The FMI functions a binary must export: those of its version common to
//! every interface, and those of each interface the XML declares (FMI 2.0,
//! section 2.1 and chapters 3 and 4; FMI 3.0, section 2.3), read from the
//! binary's dynamic symbols (ELF) or export table (PE).

use crate::schema::Description;
use object::{Object, ObjectSymbol};

const FMI2_COMMON: &[&str] = &[
    "GetTypesPlatform",
    "GetVersion",
    "SetDebugLogging",
    "Instantiate",
    "FreeInstance",
    "SetupExperiment",
    "EnterInitializationMode",
    "ExitInitializationMode",
    "Terminate",
    "Reset",
    "GetReal",
    "GetInteger",
    "GetBoolean",
    "GetString",
    "SetReal",
    "SetInteger",
    "SetBoolean",
    "SetString",
    "GetFMUstate",
    "SetFMUstate",
    "FreeFMUstate",
    "SerializedFMUstateSize",
    "SerializeFMUstate",
    "DeSerializeFMUstate",
    "GetDirectionalDerivative",
];
const FMI2_ME: &[&str] = &[
    "EnterEventMode",
    "NewDiscreteStates",
    "EnterContinuousTimeMode",
    "CompletedIntegratorStep",
    "SetTime",
    "SetContinuousStates",
    "GetDerivatives",
    "GetEventIndicators",
    "GetContinuousStates",
    "GetNominalsOfContinuousStates",
];
const FMI2_CS: &[&str] = &[
    "SetRealInputDerivatives",
    "GetRealOutputDerivatives",
    "DoStep",
    "CancelStep",
    "GetStatus",
    "GetRealStatus",
    "GetIntegerStatus",
    "GetBooleanStatus",
    "GetStringStatus",
];
const FMI3_COMMON: &[&str] = &[
    "GetVersion",
    "SetDebugLogging",
    "FreeInstance",
    "EnterInitializationMode",
    "ExitInitializationMode",
    "EnterEventMode",
    "Terminate",
    "Reset",
    "GetFloat32",
    "GetFloat64",
    "GetInt8",
    "GetUInt8",
    "GetInt16",
    "GetUInt16",
    "GetInt32",
    "GetUInt32",
    "GetInt64",
    "GetUInt64",
    "GetBoolean",
    "GetString",
    "GetBinary",
    "GetClock",
    "SetFloat32",
    "SetFloat64",
    "SetInt8",
    "SetUInt8",
    "SetInt16",
    "SetUInt16",
    "SetInt32",
    "SetUInt32",
    "SetInt64",
    "SetUInt64",
    "SetBoolean",
    "SetString",
    "SetBinary",
    "SetClock",
    "GetNumberOfVariableDependencies",
    "GetVariableDependencies",
    "GetFMUState",
    "SetFMUState",
    "FreeFMUState",
    "SerializedFMUStateSize",
    "SerializeFMUState",
    "DeserializeFMUState",
    "GetDirectionalDerivative",
    "GetAdjointDerivative",
    "EnterConfigurationMode",
    "ExitConfigurationMode",
    "GetIntervalDecimal",
    "GetIntervalFraction",
    "GetShiftDecimal",
    "GetShiftFraction",
    "SetIntervalDecimal",
    "SetIntervalFraction",
    "SetShiftDecimal",
    "SetShiftFraction",
    "EvaluateDiscreteStates",
    "UpdateDiscreteStates",
];
const FMI3_ME: &[&str] = &[
    "InstantiateModelExchange",
    "EnterContinuousTimeMode",
    "CompletedIntegratorStep",
    "SetTime",
    "SetContinuousStates",
    "GetContinuousStateDerivatives",
    "GetEventIndicators",
    "GetContinuousStates",
    "GetNominalsOfContinuousStates",
    "GetNumberOfEventIndicators",
    "GetNumberOfContinuousStates",
];
const FMI3_CS: &[&str] = &[
    "InstantiateCoSimulation",
    "EnterStepMode",
    "GetOutputDerivatives",
    "DoStep",
];
const FMI3_SE: &[&str] = &["InstantiateScheduledExecution", "ActivateModelPartition"];

/// The functions the declared version and interfaces require.
pub fn required(md: &Description) -> Vec<String> {
    type Sets = [(&'static str, &'static [&'static str]); 3];
    let (prefix, common, sets): (&str, &[&str], Sets) = if md.version == 2 {
        (
            "fmi2",
            FMI2_COMMON,
            [
                ("ModelExchange", FMI2_ME),
                ("CoSimulation", FMI2_CS),
                ("", &[]),
            ],
        )
    } else {
        (
            "fmi3",
            FMI3_COMMON,
            [
                ("ModelExchange", FMI3_ME),
                ("CoSimulation", FMI3_CS),
                ("ScheduledExecution", FMI3_SE),
            ],
        )
    };
    let mut out: Vec<String> = common.iter().map(|f| format!("{prefix}{f}")).collect();
    for (interface, fns) in sets {
        if !interface.is_empty() && md.has(interface) {
            out.extend(fns.iter().map(|f| format!("{prefix}{f}")));
        }
    }
    out
}

/// The faults of a binary: unreadable, or the required functions it lacks.
pub fn missing(binary: &[u8], md: &Description) -> Vec<String> {
    let file = match object::File::parse(binary) {
        Ok(f) => f,
        Err(e) => return vec![format!("not a shared library this checker reads: {e}")],
    };
    let mut names: Vec<String> = match file.format() {
        object::BinaryFormat::Pe => match file.exports() {
            Ok(e) => e
                .iter()
                .map(|x| String::from_utf8_lossy(x.name()).into_owned())
                .collect(),
            Err(e) => return vec![format!("its export table cannot be read: {e}")],
        },
        _ => file
            .dynamic_symbols()
            .filter(|s| s.is_definition() && s.is_global())
            .filter_map(|s| s.name().ok().map(str::to_string))
            .collect(),
    };
    names.sort();
    let lacking: Vec<String> = required(md)
        .into_iter()
        .filter(|f| names.binary_search(f).is_err())
        .collect();
    if lacking.is_empty() {
        Vec::new()
    } else {
        vec![format!(
            "does not export {} of the FMI {}.0 functions it must: {}",
            lacking.len(),
            md.version,
            lacking.join(", ")
        )]
    }
}

/// The binary's architecture as Rust names it (`x86_64`, `aarch64`), if known.
pub fn arch(binary: &[u8]) -> Option<&'static str> {
    match object::File::parse(binary).ok()?.architecture() {
        object::Architecture::X86_64 => Some("x86_64"),
        object::Architecture::Aarch64 => Some("aarch64"),
        object::Architecture::I386 => Some("x86"),
        _ => None,
    }
}
