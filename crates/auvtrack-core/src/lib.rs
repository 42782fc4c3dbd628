//! # auvtrack-core
//!
//! The mathematics of auvtrack, following the project specification
//! (`paper-spec.md`, sections A–K; the same equations are restated in
//! `docs/model.md` of the repository):
//!
//! | module | spec | what |
//! |---|---|---|
//! | [`model`] | A, B, C.1 | 5-DOF vehicle: parameters, kinematics, dynamics, nominal drift `f_i`, gain `b_i`, lumped disturbance `D_i` |
//! | [`disturbance`] | C.2 | external time-varying forces/moments as data |
//! | [`current`] | issue 4 | earth-frame ocean current acting through the relative velocity |
//! | [`mod@reference`] | E | reference trajectories and the desired yaw, pitch and speed |
//! | [`errors`] | F | body-frame tracking errors and their derivatives |
//! | [`barrier`] | G | time-varying bound `kb(t)` and the BLF terms |
//! | [`td`] | I | Han's `fhan` and the discrete tracking differentiator |
//! | [`observer`] | D | reduced-order linear ESOs (one per velocity channel) |
//! | [`control`] | H, J | backstepping ADRC with the time-varying BLF, backstepping SMC |
//! | [`integrate`] | K | fixed-step RK4 and the closed-loop sample step |
//! | [`paper`] | C, E.1, K | the paper scenario assembled from the defaults |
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

pub mod barrier;
pub mod control;
pub mod current;
pub mod disturbance;
pub mod errors;
pub mod integrate;
pub mod math;
pub mod model;
pub mod observer;
pub mod paper;
pub mod reference;
pub mod td;

pub use barrier::{BarrierBound, BarrierFallback, BarrierTerms};
pub use control::{
    BacksteppingAdrc, BacksteppingConfig, BacksteppingGains, BacksteppingSmc, Controller,
    InvalidParameter, ObserverBandwidths, SmcGains, TdParams, Telemetry,
};
pub use current::{OceanCurrent, SlowVariation};
pub use disturbance::{
    ChannelDisturbance, CompiledDisturbance, DisturbanceClock, ExternalDisturbance, SinusoidKind,
    SinusoidTerm,
};
pub use errors::BodyErrors;
pub use integrate::{ClosedLoop, Sample, rk4_step, rk4_step_from};
pub use model::{
    Attitude, AttitudeTrack, Channel, Command, InverseInertia, Plant, State, TrueFactors,
    VehicleParams,
};
pub use observer::{Rleso, RlesoBank};
pub use reference::{
    DesiredMotion, Helix, ReferencePoint, StraightLine, Trajectory, Waypoint, WaypointError,
    WaypointPath,
};
pub use td::{TrackingDifferentiator, fhan};
