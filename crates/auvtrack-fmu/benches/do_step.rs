//! Cost of a closed-loop FMU's control period against the run it wraps
//! (`cargo bench -p auvtrack-fmu`).
//!
//! * `paper_adrc::run`: `auvtrack_sim::run` of the 150 s paper scenario
//!   with the ADRC, no recorder: 15001 samples (what `auvtrack run` and
//!   the Python `run` step, less their recorders).
//! * `paper_adrc::fmu_do_step`: the closed-loop FMU of the same scenario,
//!   15001 `fmi2DoStep` calls of one period through the C interface
//!   (instantiation and initialisation not timed).
//!
//! Divide by 15001 for the time per period.

use std::ffi::{CString, c_void};
use std::sync::atomic::AtomicBool;

use auvtrack_fmu::fmi2::{
    Fmi2CallbackFunctions, fmi2DoStep, fmi2EnterInitializationMode, fmi2ExitInitializationMode,
    fmi2FreeInstance, fmi2Instantiate, fmi2SetupExperiment,
};
use auvtrack_fmu::{Fmu, PART_RESOURCE, Part, SCENARIO_RESOURCE};
use auvtrack_sim::{ControllerKind, Scenario};
use divan::{Bencher, black_box};

fn main() {
    divan::main();
}

/// Samples k = 0 … T/h of the paper run.
const PAPER_SAMPLES: u64 = 15_001;

#[divan::bench_group(sample_size = 4, sample_count = 10)]
mod paper_adrc {
    use super::*;

    #[divan::bench]
    fn run(bencher: Bencher) {
        let scenario = Scenario::load("paper").expect("built in");
        let never = AtomicBool::new(false);
        bencher.bench_local(|| {
            auvtrack_sim::run(black_box(&scenario), ControllerKind::Adrc, &mut [], &never)
                .expect("runs")
        });
    }

    #[divan::bench]
    fn fmu_do_step(bencher: Bencher) {
        let fmu = Fmu::new(
            Scenario::load("paper").expect("built in"),
            Part::ClosedLoop,
            ControllerKind::Adrc,
        )
        .expect("an FMU");
        let resources = tempfile::tempdir().expect("a temporary folder");
        std::fs::write(
            resources.path().join(SCENARIO_RESOURCE),
            fmu.scenario_resource(),
        )
        .expect("written");
        std::fs::write(resources.path().join(PART_RESOURCE), fmu.part_resource()).expect("written");
        let uri = CString::new(format!("file://{}", resources.path().display())).expect("a path");
        let guid = CString::new(fmu.guid()).expect("hex");
        let callbacks = Fmi2CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        };
        let h = fmu.scenario.simulation.step;
        bencher
            .with_inputs(|| {
                // SAFETY: the FMI calling rules: NUL-terminated strings and
                // callbacks that outlive the instance.
                unsafe {
                    let c = fmi2Instantiate(
                        c"bench".as_ptr(),
                        1,
                        guid.as_ptr(),
                        uri.as_ptr(),
                        &callbacks,
                        0,
                        0,
                    );
                    assert!(!c.is_null(), "instantiated");
                    fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
                    fmi2EnterInitializationMode(c);
                    assert_eq!(fmi2ExitInitializationMode(c), 0);
                    Instance(c)
                }
            })
            .bench_local_values(|instance: Instance| {
                for k in 0..PAPER_SAMPLES {
                    // SAFETY: a live, initialised instance.
                    let status = unsafe { fmi2DoStep(instance.0, k as f64 * h, h, 1) };
                    assert_eq!(status, 0);
                }
                instance
            });
    }
}

/// An instance freed when dropped (after the timing).
struct Instance(*mut c_void);

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: the instance of fmi2Instantiate, freed once.
        unsafe { fmi2FreeInstance(self.0) }
    }
}
