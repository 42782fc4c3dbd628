//! The `modelDescription.xml` of an FMU (FMI 2.0, co-simulation only).

use std::fmt::Write;

use crate::variables::{Causality, Fmu, MODEL_IDENTIFIER, Part, Variable};

/// `text` with the five XML special characters escaped.
fn xml(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// The shortest decimal that reads back to `x`.
fn real(x: f64) -> String {
    format!("{x:?}")
}

/// The model description of `fmu`.
pub fn model_description(fmu: &Fmu) -> String {
    let variables = fmu.variables();
    let scenario = &fmu.scenario;
    let sim = &scenario.simulation;
    let mut units: Vec<&str> = variables
        .iter()
        .map(|v| v.unit.as_str())
        .filter(|u| !u.is_empty())
        .collect();
    units.sort_unstable();
    units.dedup();
    let mut out = String::new();
    let w = &mut out;
    let _ = writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        w,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{}" description="{}" generationTool="auvtrack {}" variableNamingConvention="structured" numberOfEventIndicators="0">"#,
        xml(&format!("{} {}", scenario.name, part_title(fmu))),
        fmu.guid(),
        xml(&format!("{}: {}", part_title(fmu), scenario.description)),
        env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(
        w,
        r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false"/>"#
    );
    let _ = writeln!(w, "  <UnitDefinitions>");
    for u in &units {
        let _ = writeln!(w, r#"    <Unit name="{}"/>"#, xml(u));
    }
    let _ = writeln!(w, "  </UnitDefinitions>");
    let _ = writeln!(w, "  <LogCategories>");
    for (name, what) in [
        (
            "logStatusError",
            "errors: refused calls and values, an invalid parameter",
        ),
        ("logStatusWarning", "warnings"),
        ("logEvents", "the end of a run"),
    ] {
        let _ = writeln!(w, r#"    <Category name="{name}" description="{what}"/>"#);
    }
    let _ = writeln!(w, "  </LogCategories>");
    let _ = writeln!(
        w,
        r#"  <DefaultExperiment startTime="0.0" stopTime="{}" stepSize="{}"/>"#,
        real(sim.duration),
        real(sim.step)
    );
    let _ = writeln!(w, "  <ModelVariables>");
    for (vr, v) in variables.iter().enumerate() {
        scalar_variable(w, vr, v);
    }
    let _ = writeln!(w, "  </ModelVariables>");
    let _ = writeln!(w, "  <ModelStructure>");
    let outputs: Vec<usize> = variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality() == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    // The controller's command depends on its inputs at the same
    // communication point; the other parts' outputs on no input.
    let dependencies = if fmu.part == Part::Controller {
        let inputs: Vec<String> = variables
            .iter()
            .enumerate()
            .filter(|(_, v)| v.causality() == Causality::Input)
            .map(|(i, _)| (i + 1).to_string())
            .collect();
        inputs.join(" ")
    } else {
        String::new()
    };
    for section in ["Outputs", "InitialUnknowns"] {
        let _ = writeln!(w, "    <{section}>");
        for i in &outputs {
            let _ = writeln!(
                w,
                r#"      <Unknown index="{i}" dependencies="{dependencies}"/>"#
            );
        }
        let _ = writeln!(w, "    </{section}>");
    }
    let _ = writeln!(w, "  </ModelStructure>");
    let _ = writeln!(w, "</fmiModelDescription>");
    out
}

/// One `ScalarVariable`.
fn scalar_variable(w: &mut String, vr: usize, v: &Variable) {
    let (variability, initial) = match v.causality() {
        Causality::Parameter => ("fixed", r#" initial="exact""#),
        Causality::Input => ("continuous", ""),
        Causality::Output if v.is_integer() => ("discrete", ""),
        Causality::Output => ("continuous", ""),
    };
    let _ = writeln!(
        w,
        r#"    <ScalarVariable name="{}" valueReference="{vr}" description="{}" causality="{}" variability="{variability}"{initial}>"#,
        xml(&v.name),
        xml(&v.description),
        v.causality().name(),
    );
    let start = v
        .start
        .map_or(String::new(), |s| format!(r#" start="{}""#, real(s)));
    if v.is_integer() {
        let _ = writeln!(w, "      <Integer/>");
    } else {
        let unit = if v.unit.is_empty() {
            String::new()
        } else {
            format!(r#" unit="{}""#, xml(&v.unit))
        };
        let _ = writeln!(w, "      <Real{unit}{start}/>");
    }
    let _ = writeln!(w, "    </ScalarVariable>");
}

/// `closed loop (ADRC)`, `ADRC controller`, `plant`.
fn part_title(fmu: &Fmu) -> String {
    match fmu.part {
        Part::ClosedLoop => format!("closed loop ({})", fmu.controller.label()),
        Part::Controller => format!("{} controller", fmu.controller.label()),
        Part::Plant => "plant".to_string(),
    }
}
