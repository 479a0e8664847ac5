//! The `cafesim-worker` binary: its refusals are clear, and it gives up on an unreachable head when
//! told to. (The sessions themselves are tested by the harness in `tests/`.)

use std::process::Command;

const EXE: &str = env!("CARGO_BIN_EXE_cafesim-worker");

#[test]
fn without_a_token_the_worker_says_how_to_give_one() {
    let o = Command::new(EXE)
        .args(["--head", "http://127.0.0.1:9"])
        .env_remove("CAFESIM_TOKEN")
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("CAFESIM_TOKEN") && err.contains("--token-file"),
        "{err}"
    );
}

#[test]
fn bad_arguments_are_refused_by_name() {
    let run = |args: &[&str]| {
        let o = Command::new(EXE)
            .args(args)
            .env("CAFESIM_TOKEN", "t")
            .output()
            .unwrap();
        assert!(!o.status.success());
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    assert!(run(&["--head", "http://127.0.0.1:9", "--slots", "0"]).contains("--slots"));
    assert!(run(&["--head", "http://127.0.0.1:9", "--runner", "matlab"]).contains("--runner"));
    assert!(run(&["--head", "not a url", "--give-up-after-s", "0.5"]).contains("not a url"));
}

#[test]
fn an_unreachable_head_is_given_up_on_after_the_time_asked() {
    // Port 9 (discard) on loopback: nothing listens.
    let t0 = std::time::Instant::now();
    let o = Command::new(EXE)
        .args(["--head", "http://127.0.0.1:9", "--give-up-after-s", "1"])
        .env("CAFESIM_TOKEN", "t")
        .output()
        .unwrap();
    let took = t0.elapsed().as_secs_f64();
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("GaveUp"));
    assert!((1.0..20.0).contains(&took), "{took} s");
}
