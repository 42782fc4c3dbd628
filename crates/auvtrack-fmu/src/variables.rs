//! What an FMU of a scenario is: its part, its controller, and its
//! variables (names, causality, units, descriptions, start values), in
//! the order of their value references. The model description and the
//! running instance read the same table, so that they agree by construction.

use auvtrack_core::State;
use auvtrack_core::columns::{self, Column};
use auvtrack_core::linear::TAU_NAMES;
use auvtrack_core::remus100::INPUT_NAMES;
use auvtrack_sim::ControllerKind;
use auvtrack_sim::actuator::ObserverInput;
use auvtrack_sim::keys::KEYS;
use auvtrack_sim::montecarlo::KeyPath;
use auvtrack_sim::scenario::{Scenario, VehicleKind};
use sha2::{Digest, Sha256};

/// Which part of the closed loop an FMU is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// The whole simulation: no inputs.
    ClosedLoop,
    /// The built-in control law: measured state in, command out.
    Controller,
    /// The vehicle with its disturbances, current and actuators: command
    /// in, true state out.
    Plant,
}

impl Part {
    /// Every part, in the order of `--part`'s help.
    pub const ALL: [Part; 3] = [Part::ClosedLoop, Part::Controller, Part::Plant];

    /// Command-line form: `closed-loop`, `controller`, `plant`.
    pub fn name(self) -> &'static str {
        match self {
            Self::ClosedLoop => "closed-loop",
            Self::Controller => "controller",
            Self::Plant => "plant",
        }
    }

    /// The part named `name` ([`Self::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// The name of the FMU's shared library in `binaries/<platform>/` (and
/// the `modelIdentifier`).
pub const MODEL_IDENTIFIER: &str = "auvtrack_fmu";

/// The scenario file inside the FMU's `resources/`.
pub const SCENARIO_RESOURCE: &str = "scenario.toml";

/// The file inside `resources/` naming the part and the controller.
pub const PART_RESOURCE: &str = "part.toml";

/// The numbers an FMU exposes as parameters, by scenario key path.
const CONTROLLER_PARAMETERS: [&str; 16] = [
    "controller.gains.k1",
    "controller.gains.k2",
    "controller.gains.k3",
    "controller.gains.k4",
    "controller.gains.k5",
    "controller.gains.k6",
    "controller.gains.k7",
    "controller.gains.k8",
    "controller.barrier.kb0",
    "controller.barrier.kb_inf",
    "controller.barrier.lambda",
    "controller.observer.u",
    "controller.observer.v",
    "controller.observer.w",
    "controller.observer.q",
    "controller.observer.r",
];

/// The SMC's own parameters (`--controller smc`).
const SMC_PARAMETERS: [&str; 6] = [
    "controller.smc.eta_u",
    "controller.smc.eta_q",
    "controller.smc.eta_r",
    "controller.smc.phi_u",
    "controller.smc.phi_q",
    "controller.smc.phi_r",
];

/// An FMU's causality of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set before initialisation (variability fixed).
    Parameter,
    /// Set by the master at communication points.
    Input,
    /// Read by the master.
    Output,
}

impl Causality {
    /// The attribute value of the model description.
    pub fn name(self) -> &'static str {
        match self {
            Self::Parameter => "parameter",
            Self::Input => "input",
            Self::Output => "output",
        }
    }
}

/// Where an output's value comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    /// The vehicle's full true state vector, index i.
    Full(usize),
    /// Reference position p_d, index i.
    Reference(usize),
    /// Desired pitch θd.
    DesiredPitch,
    /// Desired yaw ψd.
    DesiredYaw,
    /// Body-frame error of the true state, index i.
    Error(usize),
    /// kb(t).
    Kb,
    /// Applied generalized input, index i (τu, τq, τr).
    Applied(usize),
    /// The plant's own input vector, index i (REMUS 100: δr, δs, n commands).
    Input(usize),
    /// The controller part's command, index i.
    Command(usize),
    /// How the run ended ([`end_code`]); an Integer.
    EndCode,
}

/// What a variable is for the running FMU.
#[derive(Clone, Debug, PartialEq)]
pub enum Role {
    /// A scenario number by key path.
    Parameter(String),
    /// Input i of the part.
    Input(usize),
    /// An output.
    Output(Output),
}

/// One variable of an FMU (its value reference is its index).
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Name (a scenario key path or a CSV column name).
    pub name: String,
    /// Unit (empty for none).
    pub unit: String,
    /// What it is.
    pub description: String,
    /// Start value (parameters and inputs).
    pub start: Option<f64>,
    /// Its role.
    pub role: Role,
}

impl Variable {
    /// Parameter, input or output.
    pub fn causality(&self) -> Causality {
        match self.role {
            Role::Parameter(_) => Causality::Parameter,
            Role::Input(_) => Causality::Input,
            Role::Output(_) => Causality::Output,
        }
    }

    /// Whether it is an Integer (`end_code`) rather than a Real.
    pub fn is_integer(&self) -> bool {
        self.role == Role::Output(Output::EndCode)
    }
}

/// The `end_code` output: 0 while the run goes on (also past the
/// scenario's duration), else why it ended: 1 a non-finite state or
/// input, 2 the pitch limit, 3 the barrier lost (the controller stopped
/// it), 4 interrupted.
pub fn end_code(end: Option<auvtrack_sim::EndReason>) -> i32 {
    use auvtrack_sim::EndReason::*;
    match end {
        None | Some(Finished) => 0,
        Some(NonFinite) => 1,
        Some(PitchLimit) => 2,
        Some(BarrierLost) => 3,
        Some(Interrupted) => 4,
    }
}

/// The description of `end_code`.
pub const END_CODE_DESCRIPTION: &str = "how the run ended: 0 running (also past the duration), 1 non-finite state or input, 2 pitch limit, 3 barrier lost; the outputs then hold the last recorded sample";

/// An FMU of a scenario: which part, which controller.
#[derive(Clone, Debug)]
pub struct Fmu {
    /// The scenario.
    pub scenario: Scenario,
    /// The part.
    pub part: Part,
    /// The controller (closed-loop and controller parts).
    pub controller: ControllerKind,
}

impl Fmu {
    /// The FMU of `part` of `scenario` with `controller`, if the part can
    /// be made of it: the split parts have no sensor model, so a scenario
    /// with `[sensors]` or `observer_input = "applied"` is refused for
    /// them; the closed-loop and controller parts need a backstepping
    /// scenario (not open loop). The error is a sentence.
    pub fn new(scenario: Scenario, part: Part, controller: ControllerKind) -> Result<Self, String> {
        let split = part != Part::ClosedLoop;
        if split && !scenario.sensors.is_ideal() {
            return Err(format!(
                "scenario `{}` models sensors ([sensors]): the {} FMU has no sensor model (the master measures); make a closed-loop FMU, or remove [sensors]",
                scenario.name,
                part.name()
            ));
        }
        if split && scenario.actuators.observer_input == ObserverInput::Applied {
            return Err(format!(
                "scenario `{}` feeds the observers the applied input (actuators.observer_input = \"applied\"), which only the plant knows: the {} FMU cannot; make a closed-loop FMU, or use \"limited\" or \"commanded\"",
                scenario.name,
                part.name()
            ));
        }
        if part != Part::Plant {
            auvtrack_sim::runner::builtin_controller(&scenario, controller)
                .map_err(|e| e.to_string())?;
        }
        Ok(Self {
            scenario,
            part,
            controller,
        })
    }

    /// The text of `resources/part.toml`.
    pub fn part_resource(&self) -> String {
        format!(
            "part = \"{}\"\ncontroller = \"{}\"\n",
            self.part.name(),
            self.controller.name()
        )
    }

    /// The text of `resources/scenario.toml`: the resolved scenario.
    pub fn scenario_resource(&self) -> String {
        self.scenario.to_toml()
    }

    /// The FMU read back from its two resources.
    pub fn from_resources(part: &str, scenario: &str) -> Result<Self, String> {
        let table: toml::Table = toml::from_str(part)
            .map_err(|e| format!("resources/{PART_RESOURCE} is not TOML: {e}"))?;
        let field = |key: &str| {
            table
                .get(key)
                .and_then(|v| v.as_str())
                .ok_or_else(|| format!("resources/{PART_RESOURCE} has no `{key}`"))
        };
        let part = field("part")?;
        let part = Part::from_name(part)
            .ok_or_else(|| format!("resources/{PART_RESOURCE}: unknown part `{part}`"))?;
        let controller = match field("controller")? {
            "adrc" => ControllerKind::Adrc,
            "smc" => ControllerKind::Smc,
            other => {
                return Err(format!(
                    "resources/{PART_RESOURCE}: unknown controller `{other}`"
                ));
            }
        };
        let scenario = Scenario::from_toml(scenario, &format!("resources/{SCENARIO_RESOURCE}"))
            .map_err(|e| e.to_string())?;
        Self::new(scenario, part, controller)
    }

    /// The FMU's GUID: a digest of the crate version, the part, the
    /// controller and the scenario, in the 8-4-4-4-12 form.
    pub fn guid(&self) -> String {
        let mut hash = Sha256::new();
        hash.update(env!("CARGO_PKG_VERSION"));
        hash.update([0]);
        hash.update(self.part_resource());
        hash.update([0]);
        hash.update(self.scenario_resource());
        let hex: String = hash.finalize()[..16]
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        format!(
            "{{{}-{}-{}-{}-{}}}",
            &hex[0..8],
            &hex[8..12],
            &hex[12..16],
            &hex[16..20],
            &hex[20..32]
        )
    }

    /// The scenario key paths exposed as parameters.
    pub fn parameter_keys(&self) -> Vec<&'static str> {
        if self.part == Part::Plant {
            return Vec::new();
        }
        let mut keys = CONTROLLER_PARAMETERS.to_vec();
        if self.controller == ControllerKind::Smc {
            keys.extend(SMC_PARAMETERS);
        }
        keys
    }

    /// The names of the vehicle's full state vector (the CSV names).
    pub fn state_names(&self) -> Vec<&'static str> {
        match self.scenario.vehicle.kind {
            VehicleKind::Wl2 => State::FIELDS.to_vec(),
            VehicleKind::Remus100 => auvtrack_core::remus100::Remus100State::FIELDS.to_vec(),
        }
    }

    /// The names of the command between the controller and the plant:
    /// τ for WL-II, the actuator commands for REMUS 100.
    pub fn command_names(&self) -> [&'static str; 3] {
        match self.scenario.vehicle.kind {
            VehicleKind::Wl2 => TAU_NAMES,
            VehicleKind::Remus100 => INPUT_NAMES,
        }
    }

    /// Every variable, in value-reference order: parameters, inputs, outputs.
    pub fn variables(&self) -> Vec<Variable> {
        let tree = toml::Value::try_from(&self.scenario).unwrap_or(toml::Value::Boolean(false));
        let mut out: Vec<Variable> = self
            .parameter_keys()
            .into_iter()
            .map(|key| {
                let doc = KEYS.iter().find(|d| d.key == key);
                let start = KeyPath::parse(key)
                    .ok()
                    .and_then(|p| p.get_number(&tree).ok().flatten());
                Variable {
                    name: key.to_string(),
                    unit: doc.map_or(String::new(), |d| unit(&d.unit)),
                    description: doc.map_or(String::new(), |d| d.meaning.to_string()),
                    start,
                    role: Role::Parameter(key.to_string()),
                }
            })
            .collect();
        let command = self.command_names();
        let output = |name: &str, slot: Output| {
            let (unit, description) = column_doc(name);
            Variable {
                name: name.to_string(),
                unit,
                description,
                start: None,
                role: Role::Output(slot),
            }
        };
        match self.part {
            Part::ClosedLoop => {}
            Part::Controller => out.extend(State::FIELDS.iter().enumerate().map(|(i, name)| {
                let (unit, description) = column_doc(name);
                Variable {
                    name: name.to_string(),
                    unit,
                    description: format!("measured {description}"),
                    start: Some(self.scenario.initial.state().to_array()[i]),
                    role: Role::Input(i),
                }
            })),
            Part::Plant => out.extend(command.iter().enumerate().map(|(i, name)| {
                let (unit, description) = command_doc(name);
                Variable {
                    name: name.to_string(),
                    unit,
                    description,
                    start: Some(0.0),
                    role: Role::Input(i),
                }
            })),
        }
        if self.part == Part::Controller {
            out.extend(command.iter().enumerate().map(|(i, name)| {
                let (unit, description) = command_doc(name);
                Variable {
                    name: name.to_string(),
                    unit,
                    description,
                    start: None,
                    role: Role::Output(Output::Command(i)),
                }
            }));
            return out;
        }
        for (i, name) in self.state_names().into_iter().enumerate() {
            out.push(output(name, Output::Full(i)));
        }
        if self.part == Part::ClosedLoop {
            for (group, slot) in LOOP_OUTPUTS {
                for (i, c) in group.iter().enumerate() {
                    let mut v = output(c.name, slot(i));
                    if matches!(v.role, Role::Output(Output::Applied(_))) {
                        v.description = over_the_last_period(&v.description);
                    }
                    out.push(v);
                }
            }
            if self.scenario.vehicle.kind == VehicleKind::Remus100 {
                for (i, name) in INPUT_NAMES.into_iter().enumerate() {
                    let (unit, description) = command_doc(name);
                    out.push(Variable {
                        name: name.to_string(),
                        unit,
                        description: over_the_last_period(&description),
                        start: None,
                        role: Role::Output(Output::Input(i)),
                    });
                }
            }
        }
        out.push(Variable {
            name: "end_code".to_string(),
            unit: String::new(),
            description: END_CODE_DESCRIPTION.to_string(),
            start: None,
            role: Role::Output(Output::EndCode),
        });
        out
    }
}

/// A key or column table unit such as `[1/s]` as an FMI unit name (`1/s`).
/// Empty for `-`, and for what no one unit name can say: several units
/// (`[N] or [N·m]`) or a unit in words (`[unit of the state]`).
fn unit(text: &str) -> String {
    let inner = text
        .strip_prefix('[')
        .and_then(|t| t.strip_suffix(']'))
        .unwrap_or(text);
    if inner == "-" || inner.contains(['[', ']', ' ']) {
        String::new()
    } else {
        inner.to_string()
    }
}

/// Columns and the output of the i-th of them.
type OutputGroup = (&'static [Column], fn(usize) -> Output);

/// The closed loop's outputs after the states, in order.
const LOOP_OUTPUTS: [OutputGroup; 6] = [
    (&columns::REFERENCE, Output::Reference),
    (&[columns::THETA_D], |_| Output::DesiredPitch),
    (&[columns::PSI_D], |_| Output::DesiredYaw),
    (&columns::ERRORS, Output::Error),
    (&[columns::KB], |_| Output::Kb),
    (&columns::APPLIED, Output::Applied),
];

/// Unit and meaning of the CSV column `name`: the column table, or for a
/// REMUS 100 state beyond the ten (φ, p, the actuator states) its
/// `initial.` key.
fn column_doc(name: &str) -> (String, String) {
    if let Some(c) = columns::SAMPLE.iter().find(|c| c.name == name) {
        return (unit(c.unit), c.meaning.to_string());
    }
    let key = format!("initial.{name}");
    KEYS.iter()
        .find(|d| d.key == key)
        .map_or((String::new(), String::new()), |d| {
            (unit(&d.unit), d.meaning.to_string())
        })
}

/// Unit and meaning of a command: τ's commanded columns for WL-II
/// (`tau_u` → `tau_u_cmd`), REMUS 100's commanded inputs (`delta_r_cmd`, …).
fn command_doc(name: &str) -> (String, String) {
    let commanded = format!("{name}_cmd");
    columns::COMMANDED
        .iter()
        .find(|c| c.name == commanded)
        .or_else(|| columns::REMUS100_COMMANDED.iter().find(|c| c.name == name))
        .map_or((String::new(), String::new()), |c| {
            (unit(c.unit), c.meaning.to_string())
        })
}

/// The meaning of a closed-loop output read from the last recorded
/// sample: at the communication point t = k h it holds the input of the
/// period before (docs/fmu.md), not the CSV row's \[t, t + h).
fn over_the_last_period(meaning: &str) -> String {
    format!(
        "{}, held over the last period [t − h, t) (0 at t = 0)",
        meaning.trim_end_matches(" over [t, t + h)")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmu(name: &str, part: Part, controller: ControllerKind) -> Fmu {
        Fmu::new(Scenario::load(name).unwrap(), part, controller).unwrap()
    }

    /// The closed loop's applied and commanded inputs at t are those of
    /// the period before, and their descriptions say so in words.
    #[test]
    fn the_closed_loops_inputs_are_described_over_the_last_period() {
        let described = |name: &str, scenario: &str| {
            fmu(scenario, Part::ClosedLoop, ControllerKind::Adrc)
                .variables()
                .into_iter()
                .find(|v| v.name == name)
                .map(|v| v.description)
                .unwrap()
        };
        let tau_u = described("tau_u", "paper");
        assert_eq!(
            tau_u,
            "surge force applied, held over the last period [t − h, t) (0 at t = 0)"
        );
        assert!(described("tau_r", "paper").starts_with("yaw moment applied, held over"));
        assert_eq!(
            described("delta_r_cmd", "remus100-helix"),
            "rudder angle commanded (REMUS 100), held over the last period [t − h, t) (0 at t = 0)"
        );
        // The controller's outputs are its command of the sample itself.
        let controller = fmu("remus100-helix", Part::Controller, ControllerKind::Adrc).variables();
        let command = controller.iter().find(|v| v.name == "delta_r_cmd");
        assert!(command.is_none_or(|v| !v.description.contains("last period")));
    }

    #[test]
    fn variables_are_parameters_then_inputs_then_outputs_with_units() {
        for part in Part::ALL {
            let f = fmu("paper", part, ControllerKind::Smc);
            let vars = f.variables();
            let order: Vec<Causality> = vars.iter().map(Variable::causality).collect();
            let mut sorted = order.clone();
            sorted.sort_by_key(|c| *c as u8);
            assert_eq!(order, sorted, "{}", part.name());
            for v in &vars {
                assert!(!v.description.is_empty(), "{} has a description", v.name);
                if v.name != "end_code" && !v.name.starts_with("controller.smc.") {
                    assert!(!v.unit.is_empty(), "{} has a unit", v.name);
                }
                if v.causality() != Causality::Output {
                    assert!(v.start.is_some_and(f64::is_finite), "{}", v.name);
                }
            }
        }
        let plant = fmu("paper", Part::Plant, ControllerKind::Adrc).variables();
        assert!(plant.iter().all(|v| v.causality() != Causality::Parameter));
        let k1 = &fmu("paper", Part::Controller, ControllerKind::Adrc).variables()[0];
        assert_eq!(
            (k1.name.as_str(), k1.start),
            ("controller.gains.k1", Some(0.3))
        );
    }

    #[test]
    fn a_unit_is_one_unit_name_or_none() {
        assert_eq!(unit("[1/s]"), "1/s");
        assert_eq!(unit("[kg·m²/s]"), "kg·m²/s");
        assert_eq!(unit("m"), "m");
        for none in [
            "-",
            "[N] or [N·m]",
            "[unit of the state]",
            "[control periods]",
        ] {
            assert_eq!(unit(none), "", "{none}");
        }
    }

    #[test]
    fn the_resources_read_back_to_the_same_fmu() {
        let f = fmu("remus100-helix", Part::ClosedLoop, ControllerKind::Smc);
        let back = Fmu::from_resources(&f.part_resource(), &f.scenario_resource()).unwrap();
        assert_eq!(back.guid(), f.guid());
        assert_eq!(back.variables(), f.variables());
        let other = fmu("remus100-helix", Part::ClosedLoop, ControllerKind::Adrc);
        assert_ne!(other.guid(), f.guid());
    }
}
