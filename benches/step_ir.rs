//! A fixed number of physics steps of one `step` benchmark case, for
//! callgrind's instruction counts (stable where the shared machine's timings
//! are not):
//!
//! `valgrind --tool=callgrind --collect-atstart=no --toggle-collect='dynimp::physics::world::World::step' target/release/deps/step_ir-HASH CASE STEPS`
//!
//! gives the instructions of STEPS calls of `World::step` (divide by STEPS
//! for one step). CASE is `wall`, `none`, `far` or `panel` (see
//! `step_cases::Case::ALL`); without arguments (as `cargo bench` runs it)
//! every case runs `STEPS_PER_RUN` steps once.

use std::hint::black_box;

use dynimp::model::Arm;

mod step_cases;
use step_cases::{Case, STEPS_PER_RUN, build_world, check_contact, pose, press_torque};

fn main() {
    // `cargo bench` passes `--bench`; the case and the count are the others.
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let cases: Vec<(&str, &str, Case)> = match args.first() {
        Some(name) => match Case::ALL.iter().find(|(n, _, _)| n == name) {
            Some(case) => vec![*case],
            None => {
                let names: Vec<&str> = Case::ALL.iter().map(|(n, _, _)| *n).collect();
                eprintln!(
                    "step_ir: unknown case '{name}' (one of {})",
                    names.join(", ")
                );
                std::process::exit(2);
            }
        },
        None => Case::ALL.to_vec(),
    };
    let steps = match args.get(1).map(|s| s.parse::<u64>()) {
        None => STEPS_PER_RUN,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!(
                "step_ir: STEPS must be a positive integer, got '{}'",
                args[1]
            );
            std::process::exit(2);
        }
    };
    let model = Arm::from_urdf_file("assets/rpy6.urdf").expect("assets/rpy6.urdf");
    let tau = press_torque(&model, &pose());
    for (name, _, case) in cases {
        let mut sim = build_world(&model, case);
        for _ in 0..steps {
            black_box(sim.step(black_box(&tau)).expect("a step"));
        }
        check_contact(case, &sim);
        println!("step_ir {name}: {steps} steps");
    }
}
