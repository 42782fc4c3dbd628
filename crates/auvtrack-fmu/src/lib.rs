//! FMI 2.0 co-simulation FMUs of auvtrack scenarios (docs/fmu.md).
//!
//! Built as a `cdylib`, this crate is the FMU's binary: it exports the
//! `fmi2*` functions ([`fmi2`]). An FMU is one part of a scenario's closed
//! loop ([`Part`]): the whole closed loop, the built-in controller, or the
//! plant; its scenario and part travel in its `resources/`, its variables
//! are [`Fmu::variables`] and its `modelDescription.xml` is
//! [`model_description`] (written by `auvtrack fmu`, read back here).

mod description;
pub mod fmi2;
mod instance;
mod parts;
mod variables;

pub use description::model_description;
pub use instance::{Instance, Message, Status};
pub use variables::{
    Causality, END_CODE_DESCRIPTION, Fmu, MODEL_IDENTIFIER, Output, PART_RESOURCE, Part, Role,
    SCENARIO_RESOURCE, Variable, end_code,
};
