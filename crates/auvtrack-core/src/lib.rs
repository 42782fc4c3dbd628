//! # auvtrack-core
//!
//! The mathematics of auvtrack, written beside the project's specification,
//! `docs/model.md` of the repository (its sections are cited as §N):
//!
//! | module | docs/model.md | what |
//! |---|---|---|
//! | [`angle`] | §1 | angles as scenario files write them: radians, or a string with its unit |
//! | [`model`] | §2–§5, §7 | 5-DOF vehicle: parameters, state, attitude, drift `f_i`, gain `b_i`, lumped disturbance `D_i` |
//! | [`disturbance`] | §6 | external time-varying forces/moments as data |
//! | [`current`] | §4 | earth-frame ocean current acting through the relative velocity |
//! | [`plant`] | §4, §15 | the [`PlantModel`] trait and the simulated 5-DOF [`Plant`] |
//! | [`mod@reference`] | §10 | reference trajectories and the desired yaw, pitch and speed |
//! | [`errors`] | §11 | body-frame tracking errors and their derivatives |
//! | [`barrier`] | §12 | time-varying bound `kb(t)` and the BLF terms |
//! | [`td`] | §9 | Han's `fhan` and the discrete tracking differentiator |
//! | [`observer`] | §8 | reduced-order linear ESOs (one per velocity channel) |
//! | [`control`] | §13, §14 | the [`Controller`] trait, backstepping ADRC with the time-varying BLF, backstepping SMC |
//! | [`invalid`] | §16 | an ill-posed parameter and the rule it breaks |
//! | [`key_table`] | — | the scenario keys a type is read from, documented by its field docs |
//! | [`linear`] | §22 | trim (steady runs) and linearisation of the 5-DOF and REMUS 100 models |
//! | [`integrate`] | §15 | fixed-step RK4 |
//! | [`closed_loop`] | §15 | one control period of the closed loop |
//! | [`paper`] | §5, §6, §10, §15 | the paper scenario assembled from the defaults |
//! | [`remus100`] | `docs/remus100.md` | the REMUS 100 6-DOF vehicle, its control allocation, nominal 5-DOF model and [`remus100::Remus100Plant`] |
//! | [`schedule`] | §15 | piecewise-constant input schedules of open-loop runs |
//!
//! The crate is `no_std` (it needs `alloc` only to hold disturbance term
//! lists); every step function works on plain `Copy` data and never
//! allocates. The elementary functions come from [`libm`] in every build
//! (see [`math`]), so results do not depend on the platform's C library.
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]
// Tests index several per-channel arrays at once; a range loop reads best there.
#![cfg_attr(test, allow(clippy::needless_range_loop))]

extern crate alloc;
// The derive `KeyTable` names the trait `::auvtrack_core::key_table::KeyTable`.
extern crate self as auvtrack_core;

pub mod angle;
pub mod barrier;
pub mod closed_loop;
pub mod columns;
pub mod control;
pub mod current;
pub mod disturbance;
pub mod errors;
pub mod integrate;
pub mod invalid;
pub mod key_table;
pub mod linear;
pub mod math;
pub mod model;
pub mod observer;
pub mod paper;
pub mod plant;
pub mod reference;
pub mod remus100;
pub mod schedule;
pub mod td;

pub use barrier::{BarrierBound, BarrierFallback, BarrierTerms};
pub use closed_loop::{ClosedLoop, Sample};
pub use control::{
    BacksteppingAdrc, BacksteppingConfig, BacksteppingGains, BacksteppingSmc,
    BacksteppingTelemetry, Controller, ObserverBandwidths, SmcGains, StopRequest, TdParams,
    Telemetry,
};
pub use current::{OceanCurrent, SlowVariation};
pub use disturbance::{
    ChannelDisturbance, DisturbanceClock, ExternalDisturbance, SinusoidKind, SinusoidTerm,
};
pub use errors::{BodyErrors, Tracking};
pub use integrate::{Stage, rk4_stages, rk4_step};
pub use invalid::{InvalidParameter, Rule};
pub use model::{Attitude, Channel, Command, State, TrueFactors, VehicleParams};
pub use observer::{Rleso, RlesoBank};
pub use plant::{Actuation, Plant, PlantInputs, PlantModel, PlantStep};
pub use reference::{
    DesiredMotion, Helix, ReferencePoint, StraightLine, Trajectory, Waypoint, WaypointError,
    WaypointPath,
};
pub use schedule::Schedule;
pub use td::{TrackingDifferentiator, fhan};
