//! The REMUS 100 open-loop step run (`docs/remus100.md` §5): from
//! rest, rudder 5° until t = 100 s, stern plane −5° until t = 50 s,
//! 1525 rpm, RK4 at h = 0.01 s for 200 s. Prints one CSV row per second
//! (t and the fifteen states) to stdout, full precision.
//!
//! `cargo run --release -p auvtrack-core --example remus100_step`

use auvtrack_core::remus100::{Remus100, Remus100State, WaterCurrent, step_input};

fn main() {
    let vehicle = Remus100::new();
    let still = WaterCurrent::default();
    let h = 0.01;
    let mut s = Remus100State::default();
    println!("t,{}", Remus100State::FIELDS.join(","));
    let row = |t: f64, s: &Remus100State| {
        let values: Vec<String> = s.to_array().iter().map(|v| format!("{v:e}")).collect();
        println!("{t},{}", values.join(","));
    };
    row(0.0, &s);
    for k in 0..20_000u32 {
        s = vehicle.rk4_step(&s, &step_input(f64::from(k) * h), &still, h);
        if (k + 1) % 100 == 0 {
            row(f64::from(k + 1) * h, &s);
        }
    }
}
