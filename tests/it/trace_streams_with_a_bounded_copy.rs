//! The trace streams to the run folder's `trace.csv` as the run goes; the
//! in-memory copy (figures, reproduce) is bounded and keeps every k-th
//! row, k fixed up front from the step count; a failing sink stops the run.

use std::io;

use dynimp::builtins;
use dynimp::columns::Column;
use dynimp::report::trace_csv::write_trace;
use dynimp::report::{Provenance, RunFiles};
use dynimp::scenario::Scenario;
use dynimp::sim::{self, RunError, RunOptions, Trace, TraceSink};
use dynimp::study::{self as report, RunOutcome as RunWritten};

/// The nominal scenario cut to 0.05 s (500 steps at dt = 1e-4 s).
fn short() -> Scenario {
    let text = builtins::scenario_text("wipe_dynamic")
        .unwrap()
        .replace("duration_s = 0.8", "duration_s = 0.05");
    Scenario::from_text(&text, "short".into(), std::path::Path::new("short.toml")).unwrap()
}

fn bits(rows: impl Iterator<Item = impl AsRef<[f64]>>) -> Vec<Vec<u64>> {
    rows.map(|r| r.as_ref().iter().map(|v| v.to_bits()).collect())
        .collect()
}

fn csv_of(trace: &Trace) -> Vec<u8> {
    let mut out = Vec::new();
    write_trace(trace, &mut out).unwrap();
    out
}

#[test]
fn the_streamed_trace_is_whole_and_the_copy_keeps_every_kth_row() {
    let scenario = short();
    // The default copy holds all of a short run's rows: the reference.
    let full = sim::run(&scenario, &RunOptions::default()).unwrap();
    let steps = full.summary.steps;
    assert_eq!(full.trace.rows().count() as u64, steps + 1);

    for (every, memory_rows) in [(1_usize, 64_u64), (3, 16)] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let options = RunOptions {
            trace_every: every,
            memory_rows,
            ..RunOptions::default()
        };
        let files = RunFiles {
            trace: true,
            plots: false,
        };
        let provenance = Provenance::current(&scenario.name);
        let written =
            report::run_into(&out, &scenario, &options, &mut [], &provenance, files).unwrap();
        let RunWritten::Completed(thin) = written else {
            panic!("the short run fails: {written:?}");
        };
        // On disk: every `every`-th row of the full trace, as the
        // in-memory writer writes them.
        let kept = Trace {
            columns: full.trace.columns.clone(),
            values: full
                .trace
                .rows()
                .step_by(every)
                .flatten()
                .copied()
                .collect(),
        };
        assert_eq!(
            std::fs::read(out.join("trace.csv")).unwrap(),
            csv_of(&kept),
            "every {every}"
        );
        // In memory: of the R kept rows, every k-th, k = ceil(R / memory_rows).
        let r = steps / every as u64 + 1;
        let k = r.div_ceil(memory_rows) as usize;
        assert!(k > 1, "the case must thin the copy");
        let copy = bits(thin.trace.rows());
        assert!(copy.len() as u64 <= memory_rows, "{} rows", copy.len());
        assert_eq!(copy, bits(kept.rows().step_by(k)), "every {every}");
        let leftovers: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .filter(|n| n != "out")
            .collect();
        assert!(leftovers.is_empty(), "{leftovers:?}");
    }
}

/// A sink that fails after `ok_rows` rows, counting what it was given.
struct FailingSink {
    ok_rows: usize,
    rows: usize,
}

impl TraceSink for FailingSink {
    fn begin(&mut self, _: &[Column]) -> io::Result<()> {
        Ok(())
    }
    fn row(&mut self, _: &[f64]) -> io::Result<()> {
        self.rows += 1;
        if self.rows > self.ok_rows {
            Err(io::Error::other("disk full"))
        } else {
            Ok(())
        }
    }
    fn finish(&mut self) -> io::Result<()> {
        Ok(())
    }
}

#[test]
fn a_failing_sink_stops_the_run_at_the_next_step() {
    let scenario = short();
    let mut sink = FailingSink {
        ok_rows: 10,
        rows: 0,
    };
    let attempt = sim::run_attempt(&scenario, &RunOptions::default(), &mut [], Some(&mut sink));
    match attempt.error() {
        Some(RunError::Trace(e)) => assert!(e.to_string().contains("disk full"), "{e}"),
        other => panic!("expected a trace error, got {other:?}"),
    }
    // Row 11 failed (recorded before step 10 integrates); nothing after it.
    assert_eq!(sink.rows, 11);
    assert_eq!(attempt.output().unwrap().summary.steps, 11);
}
