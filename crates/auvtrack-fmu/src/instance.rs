//! One FMU instance: its state machine (instantiated, initialization mode,
//! stepping, terminated), its parameters and inputs, the checks of every
//! call, and its messages. Plain Rust: the C boundary is [`crate::fmi2`].

use auvtrack_sim::ScenarioError;
use auvtrack_sim::montecarlo::scenario_with_values;

use crate::parts::{self, Running};
use crate::variables::{Causality, Fmu, Role, Variable};

/// fmi2Status.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    /// fmi2OK.
    Ok = 0,
    /// fmi2Warning.
    Warning = 1,
    /// fmi2Discard.
    Discard = 2,
    /// fmi2Error.
    Error = 3,
    /// fmi2Fatal.
    Fatal = 4,
}

/// A message for the master's logger.
#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    /// Its status.
    pub status: Status,
    /// Its category (one of the model description's `LogCategories`).
    pub category: &'static str,
    /// The text.
    pub text: String,
}

/// Where an instance is in the FMI 2.0 co-simulation state machine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    Initialization,
    /// Initialized: fmi2DoStep steps it.
    Stepping,
    /// After fmi2Terminate.
    Terminated,
}

/// Tolerance of a communication point on k h \[s\].
const POINT_TOLERANCE: f64 = 1e-9;

/// Relative tolerance of a communication step on a whole number of periods.
const STEP_TOLERANCE: f64 = 1e-9;

/// One instance of an FMU.
pub struct Instance {
    fmu: Fmu,
    variables: Vec<Variable>,
    values: Vec<f64>,
    mode: Mode,
    running: Option<Box<dyn Running>>,
    /// Control periods stepped: the FMU's time is `periods` h.
    periods: u64,
    /// Messages not yet handed to the logger.
    messages: Vec<Message>,
}

impl Instance {
    /// A new instance of `fmu`, its parameters and inputs at their start values.
    pub fn new(fmu: Fmu) -> Self {
        let variables = fmu.variables();
        let values = variables.iter().map(|v| v.start.unwrap_or(0.0)).collect();
        Self {
            fmu,
            variables,
            values,
            mode: Mode::Instantiated,
            running: None,
            periods: 0,
            messages: Vec::new(),
        }
    }

    /// The messages since the last call, oldest first.
    pub fn take_messages(&mut self) -> Vec<Message> {
        std::mem::take(&mut self.messages)
    }

    /// The FMU's time, `periods` h \[s\].
    pub fn time(&self) -> f64 {
        self.periods as f64 * self.fmu.scenario.simulation.step
    }

    fn say(&mut self, status: Status, text: String) -> Status {
        let category = match status {
            Status::Ok => "logEvents",
            Status::Warning | Status::Discard => "logStatusWarning",
            Status::Error | Status::Fatal => "logStatusError",
        };
        self.messages.push(Message {
            status,
            category,
            text,
        });
        status
    }

    /// fmi2Error with the message `text`.
    pub fn error(&mut self, text: String) -> Status {
        self.say(Status::Error, text)
    }

    /// Refuse `call` unless the instance is in one of `modes`.
    fn require(&mut self, call: &str, modes: &[Mode]) -> Result<(), Status> {
        if modes.contains(&self.mode) {
            Ok(())
        } else {
            let allowed: Vec<String> = modes.iter().map(|m| format!("{m:?}")).collect();
            Err(self.error(format!(
                "{call} is not allowed in state {:?} (only in {})",
                self.mode,
                allowed.join(", ")
            )))
        }
    }

    /// fmi2SetupExperiment: the run starts at t = 0.
    pub fn setup_experiment(&mut self, start_time: f64) -> Status {
        if let Err(s) = self.require("fmi2SetupExperiment", &[Mode::Instantiated]) {
            return s;
        }
        if start_time.abs() > POINT_TOLERANCE {
            return self.error(format!(
                "the simulation starts at t = 0 s, not at startTime = {start_time} s"
            ));
        }
        Status::Ok
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization(&mut self) -> Status {
        if let Err(s) = self.require("fmi2EnterInitializationMode", &[Mode::Instantiated]) {
            return s;
        }
        self.mode = Mode::Initialization;
        Status::Ok
    }

    /// fmi2ExitInitializationMode: the parameters validated as the CLI
    /// validates a scenario file, the part started.
    pub fn exit_initialization(&mut self) -> Status {
        if let Err(s) = self.require("fmi2ExitInitializationMode", &[Mode::Initialization]) {
            return s;
        }
        match self.ensure_running() {
            Ok(_) => {
                self.mode = Mode::Stepping;
                Status::Ok
            }
            Err(s) => s,
        }
    }

    /// The running part, started with the present parameters if it is not.
    fn ensure_running(&mut self) -> Result<&mut Box<dyn Running>, Status> {
        if self.running.is_none() {
            let running = self.start().map_err(|text| self.error(text))?;
            self.running = Some(running);
        }
        Ok(self.running.as_mut().expect("started above"))
    }

    /// The part with the present parameters and inputs.
    fn start(&self) -> Result<Box<dyn Running>, String> {
        let changed: Vec<(&str, f64)> = self
            .variables
            .iter()
            .zip(&self.values)
            .filter_map(|(v, &x)| match &v.role {
                Role::Parameter(key) if v.start.map(f64::to_bits) != Some(x.to_bits()) => {
                    Some((key.as_str(), x))
                }
                _ => None,
            })
            .collect();
        let fmu = if changed.is_empty() {
            self.fmu.clone()
        } else {
            let scenario =
                scenario_with_values(&self.fmu.scenario, &changed).map_err(|problems| {
                    ScenarioError::Invalid {
                        origin: format!(
                            "scenario `{}` with the FMU's parameters",
                            self.fmu.scenario.name
                        ),
                        problems,
                    }
                    .to_string()
                })?;
            Fmu::new(scenario, self.fmu.part, self.fmu.controller)?
        };
        let mut running = parts::start(&fmu)?;
        for (v, &x) in self.variables.iter().zip(&self.values) {
            if let Role::Input(i) = v.role {
                running.set_input(i, x);
            }
        }
        Ok(running)
    }

    /// The variable of value reference `vr`, if it is one of type Integer
    /// (`integer`) or Real.
    fn variable(&mut self, call: &str, vr: u32, integer: bool) -> Result<usize, Status> {
        let i = vr as usize;
        match self.variables.get(i) {
            Some(v) if v.is_integer() == integer => Ok(i),
            Some(v) => {
                let name = v.name.clone();
                Err(self.error(format!(
                    "{call}: `{name}` (value reference {vr}) is not of this type"
                )))
            }
            None => Err(self.error(format!("{call}: no variable has value reference {vr}"))),
        }
    }

    /// fmi2GetReal / fmi2GetInteger of value reference `vr`.
    pub fn get(&mut self, call: &str, vr: u32, integer: bool) -> Result<f64, Status> {
        let i = self.variable(call, vr, integer)?;
        match self.variables[i].role {
            Role::Parameter(_) | Role::Input(_) => Ok(self.values[i]),
            Role::Output(output) => {
                if self.mode == Mode::Instantiated {
                    let name = self.variables[i].name.clone();
                    return Err(self.error(format!(
                        "{call} of the output `{name}` is not allowed in state Instantiated: outputs are known from initialization mode on"
                    )));
                }
                Ok(self.ensure_running()?.output(output))
            }
        }
    }

    /// fmi2SetReal of value reference `vr`.
    pub fn set(&mut self, vr: u32, value: f64) -> Status {
        let i = match self.variable("fmi2SetReal", vr, false) {
            Ok(i) => i,
            Err(s) => return s,
        };
        let name = self.variables[i].name.clone();
        if !value.is_finite() {
            return self.error(format!(
                "fmi2SetReal: `{name}` = {value} refused: the value must be finite"
            ));
        }
        match self.variables[i].causality() {
            Causality::Output => self.error(format!(
                "fmi2SetReal: `{name}` is an output: it cannot be set"
            )),
            Causality::Parameter => {
                if let Err(s) = self.require(
                    &format!("fmi2SetReal of the parameter `{name}`"),
                    &[Mode::Instantiated, Mode::Initialization],
                ) {
                    return s;
                }
                self.values[i] = value;
                // Started again with the new value when next needed.
                self.running = None;
                Status::Ok
            }
            Causality::Input => {
                if let Err(s) = self.require(
                    &format!("fmi2SetReal of the input `{name}`"),
                    &[Mode::Instantiated, Mode::Initialization, Mode::Stepping],
                ) {
                    return s;
                }
                self.values[i] = value;
                if let (Some(running), Role::Input(k)) =
                    (&mut self.running, &self.variables[i].role)
                {
                    running.set_input(*k, value);
                }
                Status::Ok
            }
        }
    }

    /// fmi2DoStep from `point` over `step` seconds: a whole number of
    /// control periods from the present sample.
    pub fn do_step(&mut self, point: f64, step: f64) -> Status {
        if let Err(s) = self.require("fmi2DoStep", &[Mode::Stepping]) {
            return s;
        }
        let h = self.fmu.scenario.simulation.step;
        let now = self.time();
        if !point.is_finite() || (point - now).abs() > POINT_TOLERANCE {
            return self.error(format!(
                "fmi2DoStep: the communication point {point} s is not the FMU's time {now} s (= {} h, h = {h} s)",
                self.periods
            ));
        }
        let periods = (step / h).round();
        if !(periods >= 1.0 && (step / h - periods).abs() <= STEP_TOLERANCE * periods) {
            return self.error(format!(
                "fmi2DoStep: the communication step {step} s is not a whole multiple of the control period h = {h} s"
            ));
        }
        let periods = periods as u64;
        let result = match self.ensure_running() {
            Ok(running) => running.step(periods),
            Err(s) => return s,
        };
        self.periods += periods;
        match result {
            Ok(Some(event)) => {
                self.say(Status::Ok, event);
                Status::Ok
            }
            Ok(None) => Status::Ok,
            Err(text) => self.error(format!("fmi2DoStep: {text}")),
        }
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.require("fmi2Terminate", &[Mode::Initialization, Mode::Stepping]) {
            return s;
        }
        self.mode = Mode::Terminated;
        Status::Ok
    }

    /// fmi2Reset: as after fmi2Instantiate.
    pub fn reset(&mut self) -> Status {
        let messages = self.take_messages();
        *self = Self::new(self.fmu.clone());
        self.messages = messages;
        Status::Ok
    }
}
