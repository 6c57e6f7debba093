//! One documentation source for both FMI versions: a model's README and
//! `page.html` are written for FMI 2.0, and each FMU gets them in its own
//! version. A passage that differs is written `<!-- fmi2 -->A<!-- fmi3: B -->`
//! (inline or over lines): FMI 2.0 gets A, FMI 3.0 gets B, and a Markdown or
//! HTML view of the source shows A alone. In the FMI 3.0 text every FMI 2.0
//! function and status is then named by its FMI 3.0 counterpart; an FMI 2.0
//! name without one is an error, to be put in a marked passage.

use crate::Fmi;

/// FMI 2.0 names and the FMI 3.0 names of the same call or status.
const RENAMED: &[(&str, &str)] = &[
    ("fmi2OK", "fmi3OK"),
    ("fmi2Warning", "fmi3Warning"),
    ("fmi2Discard", "fmi3Discard"),
    ("fmi2Error", "fmi3Error"),
    ("fmi2Fatal", "fmi3Fatal"),
    ("fmi2FreeInstance", "fmi3FreeInstance"),
    ("fmi2EnterInitializationMode", "fmi3EnterInitializationMode"),
    ("fmi2ExitInitializationMode", "fmi3ExitInitializationMode"),
    // FMI 3.0 passes the tolerance and start time to fmi3EnterInitializationMode.
    ("fmi2SetupExperiment", "fmi3EnterInitializationMode"),
    ("fmi2Terminate", "fmi3Terminate"),
    ("fmi2Reset", "fmi3Reset"),
    ("fmi2GetReal", "fmi3GetFloat64"),
    ("fmi2SetReal", "fmi3SetFloat64"),
    ("fmi2GetInteger", "fmi3GetInt32"),
    ("fmi2SetInteger", "fmi3SetInt32"),
    ("fmi2GetBoolean", "fmi3GetBoolean"),
    ("fmi2SetBoolean", "fmi3SetBoolean"),
    ("fmi2GetString", "fmi3GetString"),
    ("fmi2SetString", "fmi3SetString"),
    ("fmi2GetFMUstate", "fmi3GetFMUState"),
    ("fmi2SetFMUstate", "fmi3SetFMUState"),
    ("fmi2FreeFMUstate", "fmi3FreeFMUState"),
    ("fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize"),
    ("fmi2SerializeFMUstate", "fmi3SerializeFMUState"),
    ("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"),
    (
        "fmi2GetDirectionalDerivative",
        "fmi3GetDirectionalDerivative",
    ),
    ("fmi2DoStep", "fmi3DoStep"),
    ("fmi2EnterEventMode", "fmi3EnterEventMode"),
    ("fmi2NewDiscreteStates", "fmi3UpdateDiscreteStates"),
    ("fmi2EnterContinuousTimeMode", "fmi3EnterContinuousTimeMode"),
    ("fmi2CompletedIntegratorStep", "fmi3CompletedIntegratorStep"),
    ("fmi2SetTime", "fmi3SetTime"),
    ("fmi2SetContinuousStates", "fmi3SetContinuousStates"),
    ("fmi2GetDerivatives", "fmi3GetContinuousStateDerivatives"),
    ("fmi2GetEventIndicators", "fmi3GetEventIndicators"),
    ("fmi2GetContinuousStates", "fmi3GetContinuousStates"),
    (
        "fmi2GetNominalsOfContinuousStates",
        "fmi3GetNominalsOfContinuousStates",
    ),
];

const OPEN: &str = "<!-- fmi2 -->";
const ALT: &str = "<!-- fmi3: ";
const CLOSE: &str = " -->";

/// Each `<!-- fmi2 -->A<!-- fmi3: B -->` as A (FMI 2.0) or B (FMI 3.0).
fn passages(text: &str, fmi: Fmi) -> Result<String, String> {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find(OPEN) {
        out.push_str(&rest[..at]);
        let after = &rest[at + OPEN.len()..];
        let alt = after
            .find(ALT)
            .ok_or_else(|| format!("{OPEN} without its {ALT}… -->"))?;
        let fmi2 = &after[..alt];
        let tail = &after[alt + ALT.len()..];
        let end = tail
            .find(CLOSE)
            .ok_or_else(|| format!("{ALT}… without its closing -->"))?;
        let fmi3 = &tail[..end];
        if fmi2.contains("<!--") || fmi3.contains("<!--") {
            return Err(format!("a comment inside the passage {OPEN}{fmi2}…"));
        }
        out.push_str(if fmi == Fmi::V2 { fmi2 } else { fmi3 });
        rest = &tail[end + CLOSE.len()..];
    }
    if rest.contains(ALT) {
        return Err(format!("{ALT}… without its {OPEN} before it"));
    }
    out.push_str(rest);
    Ok(out)
}

/// The text as the FMU of version `fmi` ships it.
pub fn for_version(text: &str, fmi: Fmi) -> Result<String, String> {
    match fmi {
        Fmi::V2 => passages(text, fmi),
        Fmi::V3 => {
            let kept = passages(text, fmi)?;
            let mut out = String::with_capacity(kept.len());
            let mut rest = kept.as_str();
            while let Some(at) = rest.find("fmi2") {
                out.push_str(&rest[..at]);
                let len = rest[at..]
                    .find(|c: char| !c.is_ascii_alphanumeric())
                    .unwrap_or(rest.len() - at);
                let name = &rest[at..at + len];
                let (_, new) = RENAMED
                    .iter()
                    .find(|(old, _)| *old == name)
                    .ok_or_else(|| {
                        format!(
                            "{name} has no FMI 3.0 counterpart: write the passage as \
                             <!-- fmi2 -->…<!-- fmi3: … -->"
                        )
                    })?;
                out.push_str(new);
                rest = &rest[at + len..];
            }
            out.push_str(rest);
            Ok(out)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_version_keeps_its_passages_and_fmi3_renames_the_calls() {
        let text = "Every fmi2Error from `fmi2DoStep` leaves <!-- fmi2 -->the Error \
                    state<!-- fmi3: Terminated -->.";
        assert_eq!(
            for_version(text, Fmi::V2).unwrap(),
            "Every fmi2Error from `fmi2DoStep` leaves the Error state."
        );
        assert_eq!(
            for_version(text, Fmi::V3).unwrap(),
            "Every fmi3Error from `fmi3DoStep` leaves Terminated."
        );
        assert_eq!(
            for_version("`fmi2GetDerivatives`", Fmi::V3).unwrap(),
            "`fmi3GetContinuousStateDerivatives`"
        );
    }

    #[test]
    fn a_name_without_counterpart_and_a_broken_marker_are_errors() {
        assert!(
            for_version("fmi2GetStatus", Fmi::V3)
                .unwrap_err()
                .contains("fmi2GetStatus")
        );
        assert!(for_version("fmi2GetStatus", Fmi::V2).is_ok());
        assert!(for_version("<!-- fmi2 -->a", Fmi::V2).is_err());
        assert!(for_version("<!-- fmi2 -->a<!-- fmi3: b", Fmi::V2).is_err());
        assert!(for_version("a<!-- fmi3: b -->", Fmi::V3).is_err());
        assert!(for_version("<!-- fmi2 --><!-- x --><!-- fmi3: y -->", Fmi::V2).is_err());
    }
}
