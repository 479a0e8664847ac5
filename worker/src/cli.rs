//! The worker command line, shared by `cafesim-worker` and the hidden `cafesim worker` that
//! `cafesim run` starts for its local workers.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Duration;

use crate::runner::{FakeRunner, JobRunner, SimcoreRunner};
use crate::session::{self, Stopped, WorkerOptions};

/// Arguments of a worker.
#[derive(Debug, Clone, clap::Args)]
pub struct WorkerArgs {
    /// The head (`http://HOST:PORT`).
    #[arg(long, env = "CAFESIM_HEAD")]
    pub head: String,
    /// File holding the shared secret (otherwise `CAFESIM_TOKEN`).
    #[arg(long)]
    pub token_file: Option<PathBuf>,
    /// Compute slots (default: one per core).
    #[arg(long)]
    pub slots: Option<usize>,
    /// Name leases are bound to; unique per worker (default: host name and process id).
    #[arg(long)]
    pub name: Option<String>,
    /// Job runner: `simcore`, or `fake` (deterministic results after --fake-delay-ms, for tests).
    #[arg(long, default_value = "simcore")]
    pub runner: String,
    /// Time each fake job takes (ms).
    #[arg(long, default_value_t = 20)]
    pub fake_delay_ms: u64,
    /// Fake executions after this many take --fake-stall-ms instead (for fault tests).
    #[arg(long)]
    pub fake_stall_after: Option<u64>,
    /// How long a stalled fake execution takes (ms).
    #[arg(long, default_value_t = 3_600_000)]
    pub fake_stall_ms: u64,
    /// A fake job whose key contains this fails (repeatable).
    #[arg(long)]
    pub fake_fail: Vec<String>,
    /// Append one line per fake job start and end to this file.
    #[arg(long)]
    pub attempts_log: Option<PathBuf>,
    /// Stop when no head has been reachable for this long (s).
    #[arg(long)]
    pub give_up_after_s: Option<f64>,
    /// Log JSON lines.
    #[arg(long)]
    pub log_json: bool,
}

fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "worker".into())
}

/// Runs a worker to its end; the exit code is 0 when it drained.
pub fn main_with(args: WorkerArgs) -> ExitCode {
    crate::init_logging(args.log_json, "info");
    match run(args) {
        Ok(Stopped::Drained) => ExitCode::SUCCESS,
        Ok(s) => {
            eprintln!("cafesim-worker: stopped: {s:?}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("cafesim-worker: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: WorkerArgs) -> anyhow::Result<Stopped> {
    let token = crate::read_token(args.token_file.as_deref())?;
    let slots = args
        .slots
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if slots == 0 || slots > 4096 {
        anyhow::bail!("--slots: must be 1-4096");
    }
    let name = args
        .name
        .unwrap_or_else(|| format!("{}-{}", host_name(), std::process::id()));
    let runner: Arc<dyn JobRunner> = match args.runner.as_str() {
        "simcore" => Arc::new(SimcoreRunner),
        "fake" => {
            let mut r = FakeRunner::new(
                Duration::from_millis(args.fake_delay_ms),
                args.fake_fail,
                name.clone(),
                args.attempts_log,
            )?;
            r.stall_after = args
                .fake_stall_after
                .map(|n| (n, Duration::from_millis(args.fake_stall_ms)));
            Arc::new(r)
        }
        other => anyhow::bail!("--runner: `{other}` is not simcore or fake"),
    };
    let give_up_after = match args.give_up_after_s {
        Some(s) if !(s.is_finite() && s > 0.0) => anyhow::bail!("--give-up-after-s: must be > 0"),
        s => s.map(Duration::from_secs_f64),
    };
    let opts = WorkerOptions {
        head: args.head,
        token,
        name,
        slots,
        prefetch: slots,
        runner,
        give_up_after,
        backoff_base: Duration::from_millis(200),
        backoff_cap: Duration::from_secs(30),
        drain_timeout: Duration::from_secs(60),
    };
    // The network side gets its own thread, so heartbeats never wait behind compute (the
    // simulations run on the rayon pool).
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()?;
    rt.block_on(session::run(opts))
}
