//! Stopping on request (issue 29: SIGINT/SIGTERM): the run finishes its
//! unit, writes a checkpoint and returns `Interrupted`; resuming it gives
//! the uninterrupted run's results. Its own test binary: the stop flag is
//! the process's, as a signal is.

use onedemo_train::run::{Run, RunError};
use onedemo_train::run_dir::RunDir;
use onedemo_train::training::{Start, stop, train};

mod common;
use common::{learned, tiny, train_fresh};

#[test]
fn a_stop_request_checkpoints_the_unit_and_resumes_exactly() {
    let tmp = tempfile::tempdir().expect("tmp");
    let mut config = tiny(5);
    config.iterations = 5;
    // Checkpoints at 2 and 4: a stop after 3 must write its own.
    let full = train_fresh(config.clone(), &tmp.path().join("full"));
    let dir = RunDir::new(tmp.path().join("stopped"));
    let e = train(&dir, Start::Fresh(Box::new(config)), &mut |run: &Run, _| {
        if run.iterations_done() == 3 {
            stop::request();
        }
    })
    .err()
    .expect("stopped");
    assert!(
        matches!(
            e,
            RunError::Interrupted {
                done: 3,
                total: 5,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("checkpoint is written"), "{e}");
    stop::clear();
    let saved = Run::load(&dir.checkpoint()).expect("a checkpoint");
    assert_eq!(saved.iterations_done(), 3);
    let resumed: Run =
        train(&dir, Start::Resume { total: None }, &mut |_: &Run, _| {}).expect("resumes");
    let a: Vec<_> = full.records().iter().map(learned).collect();
    let b: Vec<_> = resumed.records().iter().map(learned).collect();
    assert_eq!(
        a, b,
        "a stopped and resumed run differs from the uninterrupted one"
    );
}
