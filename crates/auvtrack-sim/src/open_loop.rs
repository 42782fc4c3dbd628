//! The open-loop "controller" (docs/model.md §15): a piecewise-constant
//! schedule of 5-DOF inputs, no feedback, no observers. For REMUS 100 the
//! schedule's actuator commands go to the plant directly
//! ([`auvtrack_core::remus100::Remus100Plant::open_loop`]) and this
//! controller's schedule is empty (it commands τ = 0, which the plant ignores).

use auvtrack_core::{Command, Controller, Schedule, State, Tracking};

/// Commands the schedule's row for the sample time t (zero before the first row).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OpenLoop {
    schedule: Schedule<Command>,
}

impl OpenLoop {
    /// The controller of `schedule`.
    pub fn new(schedule: Schedule<Command>) -> Self {
        Self { schedule }
    }
}

impl Controller for OpenLoop {
    fn name(&self) -> &str {
        "open_loop"
    }

    fn step(&mut self, t: f64, _measured: &State, _full: &[f64], _tracking: &Tracking) -> Command {
        self.schedule.at(t).unwrap_or_default()
    }

    fn observe(&mut self, _applied: &Command) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_the_row_in_force() {
        let up = Command {
            tau_u: 10.0,
            ..Command::default()
        };
        let mut c = OpenLoop::new(Schedule::new(vec![(1.0, up)]));
        let s = State::default();
        let r = Tracking::new(&s, auvtrack_core::ReferencePoint::default());
        assert_eq!(c.step(0.99, &s, &[], &r), Command::default());
        assert_eq!(c.step(1.0, &s, &[], &r), up);
    }
}
