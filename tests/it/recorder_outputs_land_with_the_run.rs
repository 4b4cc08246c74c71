//! A recorder's own output (the replay page) is written into the run's
//! staging folder, so it is renamed into place with the rest of the run, or,
//! when it cannot be written, the run leaves nothing and an earlier output
//! folder stays as it was.

use std::io;
use std::path::Path;

use dynimp::builtins;
use dynimp::report::replay::{self, ReplayRecorder};
use dynimp::report::{Provenance, RunFiles};
use dynimp::scenario::Scenario;
use dynimp::sim::{Recorder, RunOptions, StepView};
use dynimp::study::{self as report, RunOutcome as RunWritten};

use crate::support::entries;

/// The nominal scenario cut to 0.02 s (200 steps at dt = 1e-4 s).
fn short() -> Scenario {
    let text = builtins::scenario_text("wipe_dynamic")
        .unwrap()
        .replace("duration_s = 0.8", "duration_s = 0.02");
    Scenario::from_text(&text, "short".into(), Path::new("short.toml")).unwrap()
}

const FILES: RunFiles = RunFiles {
    trace: true,
    plots: false,
};

/// Counts its steps and writes the count, or fails to write.
struct Counter {
    steps: u64,
    fail: bool,
}

impl Recorder for Counter {
    fn record(&mut self, _view: &StepView) {
        self.steps += 1;
    }

    fn write_output(&mut self, dir: &Path) -> io::Result<()> {
        if self.fail {
            return Err(io::Error::other("this recorder's disk is full"));
        }
        std::fs::write(dir.join("count.txt"), self.steps.to_string())
    }
}

#[test]
fn the_replay_page_is_in_the_folder_when_it_appears() {
    let scenario = short();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut page = ReplayRecorder::new(&scenario, replay::DISPLAY_RATE_HZ).unwrap();
    let mut counter = Counter {
        steps: 0,
        fail: false,
    };
    let provenance = Provenance::current(&scenario.name);
    let written = report::run_into(
        &out,
        &scenario,
        &RunOptions::default(),
        &mut [&mut page, &mut counter],
        &provenance,
        FILES,
    )
    .unwrap();
    let RunWritten::Completed(output) = written else {
        panic!("the short run fails: {written:?}");
    };
    let names = entries(&out);
    assert!(
        names.contains(&replay::REPLAY_FILE.to_string()),
        "{names:?}"
    );
    // One record per step plus the final state.
    let count = std::fs::read_to_string(out.join("count.txt")).unwrap();
    assert_eq!(count, (output.summary.steps + 1).to_string());
    // Nothing staged is left beside the folder.
    assert_eq!(entries(dir.path()), ["out"]);
}

#[test]
fn an_output_that_cannot_be_written_leaves_the_earlier_folder() {
    let scenario = short();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let provenance = Provenance::current(&scenario.name);
    let run = |fail: bool| {
        let mut counter = Counter { steps: 0, fail };
        report::run_into(
            &out,
            &scenario,
            &RunOptions::default(),
            &mut [&mut counter],
            &provenance,
            FILES,
        )
    };
    run(false).unwrap();
    let earlier = entries(&out);
    let summary = std::fs::read(out.join("summary.json")).unwrap();
    let result = run(true);
    assert!(
        matches!(&result, Err(e) if e.to_string().contains("disk is full")),
        "{result:?}"
    );
    assert_eq!(entries(&out), earlier);
    assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), summary);
    assert_eq!(entries(dir.path()), ["out"]);
}
