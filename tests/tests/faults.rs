//! Fault scenarios of RELIABILITY.md on the localhost harness: a worker killed (S1), a worker
//! frozen past its lease (S3), the head killed and restarted (S4), malformed and oversized
//! messages (S10), a wrong token (S11), a bad study (S13), a failing reference, a worker drained
//! by SIGTERM. The fake runner makes the timing exact; its attempts log is the ground truth of
//! what ran.

use std::collections::HashSet;
use std::path::Path;
use std::time::Duration;

use cafesim_tests::{
    acknowledged, fake_runner, serial, wait_for, Attempts, Harness, Setup, FAST_LEASES,
};

const EXE: &str = env!("CARGO_BIN_EXE_cafesim-under-test");
/// The demo study, its results from the fake runner.
const DEMO: &str = concat!(
    "simulator = \"fake\"\n",
    include_str!("../../studies/demo.toml")
);

fn ends(log: &Path) -> usize {
    Attempts::read(log).events("end").count()
}

/// How many executions `worker` has started.
fn starts_of(log: &Path, worker: &str) -> usize {
    Attempts::read(log)
        .events("start")
        .filter(|s| s.worker == worker)
        .count()
}

/// Every variant exactly once in the export.
fn assert_exactly_once(
    h: &Harness,
    data: &Path,
    n: usize,
) -> std::collections::HashMap<String, std::collections::HashMap<String, String>> {
    let export = h.export(data);
    let rows = export.by_key();
    assert_eq!((export.rows.len(), rows.len()), (n, n));
    rows
}

#[test]
fn s1_a_worker_killed_mid_run_its_jobs_run_elsewhere_and_every_result_is_stored_once() {
    let _g = serial();
    let Setup {
        mut h,
        study,
        data,
        log,
        log_s,
    } = Harness::with_study(EXE, "demo.toml", DEMO);
    let (mut head, url) = h.head(&data, Some(&study), 0, &FAST_LEASES);
    // w1 runs 20 jobs, then its next executions stall: it is certainly mid-job when killed.
    let mut w1_args = fake_runner(&log_s, "25");
    w1_args.extend(["--fake-stall-after", "20"]);
    let mut w1 = h.fake_worker(&url, "w1", &w1_args, None);
    let _w2 = h.fake_worker(&url, "w2", &fake_runner(&log_s, "25"), None);
    assert!(wait_for(Duration::from_secs(30), || starts_of(&log, "w1") > 20));
    w1.kill9();
    let st = head.expect_exit(Duration::from_secs(120));
    assert!(st.success(), "head: {st}\n{}", head.log());
    assert_exactly_once(&h, &data, 294);
    let a = Attempts::read(&log);
    // w1 held leases when it died (a running job and a prefetched one): they expired and ran on w2.
    let w1_unfinished: Vec<_> = a
        .events("start")
        .filter(|s| {
            s.worker == "w1"
                && !a
                    .events("end")
                    .any(|e| e.worker == "w1" && e.job == s.job && e.attempt == s.attempt)
        })
        .collect();
    assert!(
        !w1_unfinished.is_empty(),
        "w1 was killed while running a job"
    );
    for s in &w1_unfinished {
        assert!(
            a.events("end").any(|e| e.job == s.job && e.worker == "w2"),
            "{} was not re-run",
            s.key
        );
    }
    assert!(head.log().contains("lease expired"), "the expiry is logged");
}

#[test]
fn s3_a_worker_frozen_past_its_lease_and_resumed_leaves_one_result_per_job() {
    let _g = serial();
    let Setup {
        mut h,
        study,
        data,
        log,
        log_s,
    } = Harness::with_study(EXE, "demo.toml", DEMO);
    let (mut head, url) = h.head(&data, Some(&study), 0, &FAST_LEASES);
    // w1 runs 20 jobs; its later executions take 2.5 s, so it is frozen mid-job.
    let mut w1_args = fake_runner(&log_s, "40");
    w1_args.extend(["--fake-stall-after", "20", "--fake-stall-ms", "2500"]);
    let mut w1 = h.fake_worker(&url, "w1", &w1_args, None);
    let _w2 = h.fake_worker(&url, "w2", &fake_runner(&log_s, "40"), None);
    assert!(wait_for(Duration::from_secs(30), || starts_of(&log, "w1") > 20));
    w1.signal("-STOP");
    // Well past the 1.5 s TTL: w1's leases expire and w2 runs those jobs.
    std::thread::sleep(Duration::from_secs(4));
    w1.signal("-CONT");
    let st = head.expect_exit(Duration::from_secs(120));
    assert!(st.success(), "head: {st}\n{}", head.log());
    let s = w1.expect_exit(Duration::from_secs(30));
    assert!(
        s.success(),
        "the resumed worker carries on and drains: {s}\n{}",
        w1.log()
    );
    assert_exactly_once(&h, &data, 294);
    let hl = head.log();
    assert!(hl.contains("lease expired"), "{hl}");
    // The job w1 was running when frozen ran twice; its second result was acknowledged as a
    // duplicate (first commit wins), never stored twice.
    let starts = Attempts::read(&log).starts_by_key();
    assert!(
        starts.values().any(|&n| n >= 2),
        "a job ran on both workers"
    );
    assert!(hl.contains("duplicate result acknowledged"), "{hl}");
}

#[test]
fn s4_the_head_killed_and_restarted_resumes_loses_nothing_acknowledged_and_reruns_nothing_stored() {
    let _g = serial();
    let Setup {
        mut h,
        study,
        data,
        log,
        log_s,
    } = Harness::with_study(EXE, "demo.toml", DEMO);
    let port = Harness::free_port();
    let (mut head, url) = h.head(&data, Some(&study), port, &FAST_LEASES);
    let mut w1 = h.fake_worker(&url, "w1", &fake_runner(&log_s, "20"), None);
    let mut w2 = h.fake_worker(&url, "w2", &fake_runner(&log_s, "20"), None);
    assert!(wait_for(Duration::from_secs(30), || ends(&log) >= 100));
    head.kill9();
    // What the workers saw acknowledged before the crash must all be in the store.
    let acked: HashSet<u64> = acknowledged(&w1.log())
        .into_iter()
        .chain(acknowledged(&w2.log()))
        .collect();
    assert!(
        acked.len() >= 50,
        "acknowledged before the crash: {}",
        acked.len()
    );
    let before = h.export(&data).by_key();
    let stored_idx: HashSet<String> = before.keys().cloned().collect();
    let attempts_at_crash = Attempts::read(&log).lines.len();
    let keys_by_job: std::collections::HashMap<u64, String> = Attempts::read(&log)
        .lines
        .iter()
        .map(|l| (l.job, l.key.clone()))
        .collect();
    for j in &acked {
        assert!(
            stored_idx.contains(&keys_by_job[j]),
            "acknowledged job {j} was lost"
        );
    }
    // Restart on the same port: the workers reconnect, re-attach, and the run resumes.
    let mut again = FAST_LEASES.to_vec();
    again.push("--resume");
    let (mut head2, _) = h.head(&data, None, port, &again);
    let st = head2.expect_exit(Duration::from_secs(120));
    assert!(st.success(), "restarted head: {st}\n{}", head2.log());
    for w in [&mut w1, &mut w2] {
        let s = w.expect_exit(Duration::from_secs(30));
        assert!(s.success(), "{}: {s}\n{}", w.name, w.log());
    }
    let rows = assert_exactly_once(&h, &data, 294);
    // Nothing stored before the crash ran again after it.
    let after = &Attempts::read(&log).lines[attempts_at_crash..];
    for l in after.iter().filter(|l| l.event == "start") {
        assert!(
            !stored_idx.contains(&l.key),
            "{} was stored before the crash and ran again",
            l.key
        );
    }
    // Results from before the crash keep their epoch; the rest come from the second head.
    let epochs: HashSet<&str> = rows.values().map(|r| r["epoch"].as_str()).collect();
    assert_eq!(epochs, HashSet::from(["1", "2"]));
    for (k, r) in &before {
        assert_eq!(
            rows[k]["committed_unix_ns"], r["committed_unix_ns"],
            "{k} changed"
        );
    }
}

#[test]
fn s11_a_worker_with_a_wrong_token_is_refused_and_gets_no_work() {
    let _g = serial();
    let Setup {
        mut h,
        study,
        data,
        log,
        log_s,
    } = Harness::with_study(EXE, "demo.toml", DEMO);
    let (mut head, url) = h.head(&data, Some(&study), 0, &[]);
    let mut bad = h.fake_worker(
        &url,
        "intruder",
        &fake_runner(&log_s, "1"),
        Some("not-the-token"),
    );
    let s = bad.expect_exit(Duration::from_secs(30));
    assert!(!s.success());
    assert!(bad.log().contains("Unauthenticated"), "{}", bad.log());
    assert!(head.log().contains("wrong or missing token"));
    // The operator service is behind the same check.
    let (st, _, err) = {
        let mut other = Harness::new(EXE);
        other.token = "wrong".into();
        other.cli(&["watch", "--head", &url])
    };
    assert!(!st.success() && err.contains("token"), "{err}");
    // Then a worker with the token runs the whole study; the intruder ran nothing.
    let _good = h.fake_worker(&url, "w1", &fake_runner(&log_s, "1"), None);
    let st = head.expect_exit(Duration::from_secs(60));
    assert!(st.success(), "{}", head.log());
    let a = Attempts::read(&log);
    assert!(a.lines.iter().all(|l| l.worker == "w1"));
    assert_exactly_once(&h, &data, 294);
}

#[test]
fn s13_a_bad_study_is_refused_before_anything_is_dispatched_or_stored() {
    let _g = serial();
    let mut h = Harness::new(EXE);
    let bad = h.write("bad.toml", &DEMO.replace("\"eng12\"", "\"eng99\""));
    let data = h.path("data");
    let (st, _, err) = h.cli(&[
        "head",
        "--listen",
        "127.0.0.1:0",
        "--data",
        &data.display().to_string(),
        "--study",
        &bad.display().to_string(),
    ]);
    assert!(!st.success());
    assert!(
        err.contains("bad.toml") && err.contains("line 11") && err.contains("eng99"),
        "{err}"
    );
    assert!(!data.exists(), "nothing was written");
    let (st, _, err) = h.cli(&[
        "run",
        &bad.display().to_string(),
        "--data",
        &data.display().to_string(),
    ]);
    assert!(!st.success() && err.contains("eng99"), "{err}");
    assert!(!data.exists());
    // A head waiting for a study refuses a bad submission and takes a good one.
    let (mut head, url) = h.head(&data, None, 0, &[]);
    let (st, _, err) = h.cli(&["submit", &bad.display().to_string(), "--head", &url]);
    assert!(!st.success() && err.contains("line 11"), "{err}");
    // So does it a study of more variants than its limit, before building them.
    let big = h.write("big.toml", &format!("max_variants = 100\n{DEMO}"));
    let (st, _, err) = h.cli(&["submit", &big.display().to_string(), "--head", &url]);
    assert!(
        !st.success() && err.contains("294 variants") && err.contains("limit of 100"),
        "{err}"
    );
    let good = h.write("demo.toml", DEMO);
    let (st, out, err) = h.cli(&["submit", &good.display().to_string(), "--head", &url]);
    assert!(st.success(), "{err}");
    assert!(out.contains("294 variants, 18 references"), "{out}");
    let log = h.path("attempts.log");
    let log_s = log.display().to_string();
    let _w = h.fake_worker(&url, "w1", &fake_runner(&log_s, "1"), None);
    let st = head.expect_exit(Duration::from_secs(60));
    assert!(st.success(), "{}", head.log());
    assert_exactly_once(&h, &data, 294);
}

#[test]
fn a_failing_reference_blocks_its_dependents_and_the_run_ends_with_a_failure_report() {
    let _g = serial();
    let Setup {
        mut h,
        study,
        data,
        log_s,
        ..
    } = Harness::with_study(EXE, "demo.toml", DEMO);
    let (mut head, url) = h.head(&data, Some(&study), 0, &[]);
    let failing = "pickup/base/conv/eng19/6AU/MR3/AERO0/ROLL0";
    let mut args = fake_runner(&log_s, "1");
    args.extend(["--fake-fail", failing]);
    let _w1 = h.fake_worker(&url, "w1", &args, None);
    let _w2 = h.fake_worker(&url, "w2", &args, None);
    let st = head.expect_exit(Duration::from_secs(60));
    assert!(
        !st.success(),
        "a run with a failed reference is not a success"
    );
    let l = head.log();
    // The reference's 11 dependents (3 transmissions x 2 AERO x 2 ROLL on MR3, which is sized
    // anew, minus the reference itself) are blocked; the other 282 variants are stored.
    assert!(
        l.contains(&format!("failed {failing}: fake failure")),
        "{l}"
    );
    assert!(l.contains("282 of 294 variants stored"), "{l}");
    assert!(l.contains("1 failed, 11 blocked"), "{l}");
    let rows = h.export(&data).by_key();
    let blocked = 294 - 1 - rows.len();
    assert_eq!(
        blocked, 11,
        "3 x 2 x 2 - 1 dependents of the failed reference"
    );
    let (_, status, _) = h.cli(&["status", "--data", &data.display().to_string()]);
    assert!(
        status.contains("1 failed, 11 blocked") && status.contains(failing),
        "{status}"
    );
    let blocked_lines = status
        .lines()
        .filter(|l| l.contains(&format!("blocked: its reference {failing} failed")))
        .count();
    assert_eq!(blocked_lines, 11, "{status}");
}

#[test]
fn a_worker_given_sigterm_drains_hands_back_its_queue_and_exits_cleanly() {
    let _g = serial();
    let Setup {
        mut h,
        study,
        data,
        log,
        log_s,
    } = Harness::with_study(EXE, "demo.toml", DEMO);
    let (mut head, url) = h.head(&data, Some(&study), 0, &[]);
    let mut w1 = h.fake_worker(&url, "w1", &fake_runner(&log_s, "20"), None);
    let _w2 = h.fake_worker(&url, "w2", &fake_runner(&log_s, "20"), None);
    assert!(wait_for(Duration::from_secs(30), || ends(&log) >= 30));
    w1.signal("-TERM");
    let s = w1.expect_exit(Duration::from_secs(30));
    assert!(s.success(), "{s}\n{}", w1.log());
    assert!(head.log().contains("worker drained"));
    let st = head.expect_exit(Duration::from_secs(120));
    assert!(st.success(), "{}", head.log());
    assert_exactly_once(&h, &data, 294);
    // Nothing w1 started was left unfinished: it finished what it ran before leaving.
    let a = Attempts::read(&log);
    let w1_starts = a.events("start").filter(|l| l.worker == "w1").count();
    let w1_ends = a.events("end").filter(|l| l.worker == "w1").count();
    assert_eq!(w1_starts, w1_ends);
    // No lease had to expire: the drained worker handed its queue back.
    assert!(!head.log().contains("lease expired"), "{}", head.log());
}

/// Name and length of every file of a directory.
fn snapshot(dir: &Path) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_file() {
            let b = std::fs::read(&p).unwrap();
            out.push((p.display().to_string(), b.len()));
        }
    }
    out.sort();
    out
}

#[test]
fn s14_a_missing_damaged_or_foreign_store_is_refused_and_nothing_is_deleted() {
    let _g = serial();
    let mut h = Harness::new(EXE);
    let study = h.write("demo.toml", DEMO);
    let data = h.path("data");
    let d = data.display().to_string();
    // A restart (--resume) on a directory without a store refuses to start empty.
    let (st, _, err) = h.cli(&["head", "--listen", "127.0.0.1:0", "--data", &d, "--resume"]);
    assert!(!st.success() && err.contains("no store"), "{err}");
    assert!(!data.join("store").exists(), "nothing created");
    // A finished run's store, then damaged: refused with the store named, and not modified.
    let log = h.path("attempts.log");
    let log_s = log.display().to_string();
    let (mut head, url) = h.head(&data, Some(&study), 0, &[]);
    let _w = h.fake_worker(&url, "w1", &fake_runner(&log_s, "1"), None);
    assert!(head.expect_exit(Duration::from_secs(60)).success());
    // Another study's store is refused.
    let other = h.write(
        "other.toml",
        &DEMO.replace("name = \"demo\"", "name = \"other\""),
    );
    let (st, _, err) = h.cli(&[
        "head",
        "--listen",
        "127.0.0.1:0",
        "--data",
        &d,
        "--study",
        &other.display().to_string(),
    ]);
    assert!(
        !st.success() && err.contains("belongs to study `demo`"),
        "{err}"
    );
    let db = data.join("store").join("db");
    let mut bytes = std::fs::read(&db).unwrap();
    for b in &mut bytes[100..140] {
        *b ^= 0x5a;
    }
    std::fs::write(&db, &bytes).unwrap();
    let before = snapshot(&data.join("store"));
    let (st, _, err) = h.cli(&["head", "--listen", "127.0.0.1:0", "--data", &d, "--resume"]);
    assert!(!st.success(), "a damaged store is refused");
    assert!(
        err.contains(&format!("store {}", data.join("store").display())) && err.contains("corrupt"),
        "{err}"
    );
    let (st, _, err) = h.cli(&["status", "--data", &d]);
    assert!(!st.success() && err.contains("corrupt"), "{err}");
    // No file is deleted or truncated. (sled 0.34.7's recovery may rewrite the damaged part of its
    // log while refusing it, so the bytes are not compared: README "Recovering a damaged store".)
    assert_eq!(
        snapshot(&data.join("store")),
        before,
        "no file deleted or truncated"
    );
}

#[test]
fn s15_with_every_worker_lost_the_run_waits_and_resumes_when_workers_return() {
    let _g = serial();
    let Setup {
        mut h,
        study,
        data,
        log,
        log_s,
    } = Harness::with_study(EXE, "demo.toml", DEMO);
    let (mut head, url) = h.head(&data, Some(&study), 0, &FAST_LEASES);
    let mut w1 = h.fake_worker(&url, "w1", &fake_runner(&log_s, "20"), None);
    let mut w2 = h.fake_worker(&url, "w2", &fake_runner(&log_s, "20"), None);
    assert!(wait_for(Duration::from_secs(30), || ends(&log) >= 40));
    w1.kill9();
    w2.kill9();
    // Three TTLs without workers: the head neither exits nor gives the jobs up.
    std::thread::sleep(Duration::from_millis(4500));
    assert!(
        head.wait(Duration::ZERO).is_none(),
        "the head waits for workers"
    );
    assert!(
        head.log().contains("no worker is connected"),
        "{}",
        head.log()
    );
    let _w3 = h.fake_worker(&url, "w3", &fake_runner(&log_s, "1"), None);
    let st = head.expect_exit(Duration::from_secs(60));
    assert!(st.success(), "{}", head.log());
    assert_exactly_once(&h, &data, 294);
}

#[test]
fn an_operator_watches_and_cancels_a_run_which_resumes_on_the_next_start() {
    let _g = serial();
    let Setup {
        mut h,
        study,
        data,
        log,
        log_s,
    } = Harness::with_study(EXE, "demo.toml", DEMO);
    let port = Harness::free_port();
    let (mut head, url) = h.head(&data, Some(&study), port, &FAST_LEASES);
    let mut w1 = h.fake_worker(&url, "w1", &fake_runner(&log_s, "20"), None);
    assert!(wait_for(Duration::from_secs(30), || ends(&log) >= 20));
    let (st, out, err) = h.cli(&["cancel", "--head", &url]);
    assert!(st.success(), "{err}");
    assert!(out.contains("cancelled"));
    // The head stops cleanly (exit 0: the run is resumable), and so does its worker.
    let st = head.expect_exit(Duration::from_secs(30));
    assert!(st.success(), "{}", head.log());
    assert!(head.log().contains("run cancelled"), "{}", head.log());
    assert!(
        w1.expect_exit(Duration::from_secs(30)).success(),
        "{}",
        w1.log()
    );
    let stored = h.export(&data).rows.len();
    assert!((20..294).contains(&stored), "{stored}");
    // Started again, it resumes: the stored jobs do not run again, the rest do.
    let before = Attempts::read(&log).lines.len();
    let (mut head, url) = h.head(
        &data,
        None,
        port,
        &["--resume", "--reconnect-grace-s", "0.2"],
    );
    let watcher = {
        let url = url.clone();
        let token = h.token.clone();
        std::thread::spawn(move || {
            let out = std::process::Command::new(EXE)
                .args(["watch", "--head", &url])
                .env("CAFESIM_TOKEN", token)
                .output()
                .unwrap();
            String::from_utf8_lossy(&out.stdout).into_owned()
        })
    };
    let _w2 = h.fake_worker(&url, "w2", &fake_runner(&log_s, "5"), None);
    assert!(
        head.expect_exit(Duration::from_secs(60)).success(),
        "{}",
        head.log()
    );
    let rows = assert_exactly_once(&h, &data, 294);
    let after = &Attempts::read(&log).lines[before..];
    assert_eq!(
        after.iter().filter(|l| l.event == "start").count(),
        294 - stored
    );
    assert!(rows.values().any(|r| r["epoch"] == "2"));
    let watched = watcher.join().unwrap();
    assert!(
        watched.contains("finished") && watched.contains("294/294 done"),
        "{watched}"
    );
}
