//! The scheduler: the state of every job of a run, owned by the head's event loop and changed only
//! there. It holds no I/O and takes the time as an argument, so it is tested directly.
//!
//! A job is waiting (for its reference), ready, leased to a worker session, done, failed or
//! blocked (its reference failed). References come first: a dependent becomes ready only when its
//! reference's result is stored (flushed), with the reference's sized values (report
//! "Inheritance"). Leases are soft state: a lease lives while its session is heard from within the
//! lease TTL; when it expires the job is ready again and the attempt is counted; after
//! `max_attempts` the job fails with the reason and its dependents are blocked (RELIABILITY.md
//! §0.8: bounded retries, never hang).

use std::collections::{HashMap, VecDeque};
use std::time::{Duration, Instant};

use simcore::job::{Inherited, JobKind, JobResult};

use crate::study::Study;

/// Where a job is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JobState {
    /// Its reference has no stored result yet.
    Waiting,
    /// It can be dispatched.
    Ready,
    /// A worker holds it.
    Leased,
    /// Its result is stored.
    Done,
    /// It failed (the reason is in [`Scheduler::failures`]).
    Failed,
    /// Its reference failed.
    Blocked,
}

/// A lease: which session holds the job, for which attempt.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Lease {
    /// The session.
    pub session: u64,
    /// The worker the token is bound to.
    pub worker: String,
    /// The attempt.
    pub attempt: u32,
    /// When it was leased (or re-attached).
    pub since: Instant,
}

/// A lease that expired.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Expired {
    /// The job.
    pub job: u32,
    /// The lease.
    pub lease: Lease,
    /// True when that was the last attempt allowed (the job failed).
    pub gave_up: bool,
    /// True when the job ran past the job timeout (its worker was still heard from).
    pub timed_out: bool,
}

/// What became of a held lease a worker presented on reconnecting.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reattach {
    /// The lease is the session's again.
    Attached,
    /// The job is done, failed, or leased under another attempt: the worker drops it.
    Dropped,
}

/// Counts of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counts {
    /// Jobs in the run.
    pub total: usize,
    /// Stored.
    pub done: usize,
    /// Failed.
    pub failed: usize,
    /// Blocked by a failed reference.
    pub blocked: usize,
    /// Leased now.
    pub running: usize,
    /// Attempts that ended without a result (lease expired).
    pub expired: usize,
}

/// The state of every job of a run.
pub struct Scheduler {
    state: Vec<JobState>,
    attempts: Vec<u32>,
    reference: Vec<Option<u32>>,
    dependents: HashMap<u32, Vec<u32>>,
    inherited: HashMap<u32, (String, Inherited)>,
    ready: VecDeque<u32>,
    leases: HashMap<u32, Lease>,
    last_seen: HashMap<u64, Instant>,
    failures: Vec<(u32, String)>,
    /// Jobs blocked since the last [`Scheduler::take_blocked`], with their failed reference.
    newly_blocked: Vec<(u32, u32)>,
    counts: Counts,
    max_attempts: u32,
}

impl Scheduler {
    /// The jobs of `study`, with the results `stored` yields (variant index and result) marked
    /// done: a resumed run runs only the rest. References that are not stored are ready first,
    /// then the dependents whose reference is stored.
    pub fn new(
        study: &Study,
        stored: impl IntoIterator<Item = (u32, JobResult)>,
        max_attempts: u32,
    ) -> Self {
        let mut s = Self::unstarted(study, max_attempts);
        for (idx, r) in stored {
            s.mark_stored(idx, &r);
        }
        s.queue_ready();
        s
    }

    /// The jobs of `study`, none stored yet and none ready: mark what is stored with
    /// [`Scheduler::mark_stored`] (e.g. while the store is scanned), then [`Scheduler::queue_ready`].
    pub fn unstarted(study: &Study, max_attempts: u32) -> Self {
        let n = study.variants.len();
        let mut s = Self {
            state: vec![JobState::Waiting; n],
            attempts: vec![0; n],
            reference: study.variants.iter().map(|v| v.reference).collect(),
            dependents: HashMap::new(),
            inherited: HashMap::new(),
            ready: VecDeque::new(),
            leases: HashMap::new(),
            last_seen: HashMap::new(),
            failures: Vec::new(),
            newly_blocked: Vec::new(),
            counts: Counts {
                total: n,
                ..Counts::default()
            },
            max_attempts: max_attempts.max(1),
        };
        for (i, v) in study.variants.iter().enumerate() {
            if let Some(r) = v.reference {
                s.dependents.entry(r).or_default().push(i as u32);
            }
        }
        s
    }

    /// A result found stored before the run started: the job is done, and a reference keeps the
    /// values its dependents inherit (never the result itself).
    pub fn mark_stored(&mut self, idx: u32, r: &JobResult) {
        if let Some(st) = self.state.get_mut(idx as usize) {
            if *st == JobState::Done {
                return;
            }
            *st = JobState::Done;
            self.counts.done += 1;
            if self.dependents.contains_key(&idx) {
                self.inherited.insert(idx, inherit(r));
            }
        }
    }

    /// Queues what can run once the stored results are marked: the references not stored, then
    /// the dependents whose reference is stored.
    pub fn queue_ready(&mut self) {
        let n = self.state.len() as u32;
        let (refs, deps): (Vec<u32>, Vec<u32>) = (0..n)
            .filter(|&i| self.state[i as usize] == JobState::Waiting)
            .partition(|&i| self.reference[i as usize].is_none());
        for i in refs {
            self.make_ready(i);
        }
        for i in deps {
            if let Some(r) = self.reference[i as usize] {
                if self.state[r as usize] == JobState::Done {
                    self.make_ready(i);
                }
            }
        }
    }

    fn make_ready(&mut self, i: u32) {
        self.state[i as usize] = JobState::Ready;
        self.ready.push_back(i);
    }

    /// Counts now.
    pub fn counts(&self) -> Counts {
        Counts {
            running: self.leases.len(),
            ..self.counts
        }
    }

    /// True when every job is done, failed or blocked.
    pub fn finished(&self) -> bool {
        let c = self.counts;
        c.done + c.failed + c.blocked == c.total
    }

    /// State of a job.
    pub fn state(&self, job: u32) -> Option<JobState> {
        self.state.get(job as usize).copied()
    }

    /// The lease of a job, if leased.
    pub fn lease(&self, job: u32) -> Option<&Lease> {
        self.leases.get(&job)
    }

    /// Failed jobs with their reasons, in the order they failed.
    pub fn failures(&self) -> &[(u32, String)] {
        &self.failures
    }

    /// Jobs ready now (some entries of the queue may be stale; this counts live ones).
    pub fn ready_len(&self) -> usize {
        self.ready
            .iter()
            .filter(|&&i| self.state[i as usize] == JobState::Ready)
            .count()
    }

    /// What a job does: size a reference, or run a dependent with its reference's stored values.
    /// `None` for a dependent whose reference is not stored (it is not ready).
    pub fn kind(&self, job: u32) -> Option<JobKind> {
        match self.reference.get(job as usize)? {
            None => Some(JobKind::SizeReference),
            Some(r) => self
                .inherited
                .get(r)
                .map(|(key, inherited)| JobKind::Dependent {
                    reference: key.clone(),
                    inherited: *inherited,
                }),
        }
    }

    /// Notes that a session was heard from at `now` (any message renews its leases).
    pub fn seen(&mut self, session: u64, now: Instant) {
        self.last_seen.insert(session, now);
    }

    /// Leases up to `n` ready jobs to `session` (worker `worker`): (job, attempt).
    pub fn take(&mut self, session: u64, worker: &str, n: usize, now: Instant) -> Vec<(u32, u32)> {
        self.last_seen.entry(session).or_insert(now);
        let mut out = Vec::new();
        while out.len() < n {
            let Some(i) = self.ready.pop_front() else {
                break;
            };
            if self.state[i as usize] != JobState::Ready {
                continue; // stale entry (re-attached or returned twice)
            }
            self.state[i as usize] = JobState::Leased;
            self.attempts[i as usize] += 1;
            let attempt = self.attempts[i as usize];
            self.leases.insert(
                i,
                Lease {
                    session,
                    worker: worker.to_string(),
                    attempt,
                    since: now,
                },
            );
            out.push((i, attempt));
        }
        out
    }

    /// A reconnecting worker presents a lease it still holds (its token already verified): it is
    /// re-attached to the new session when the job is still the worker's to finish, or ready and
    /// unleased (after a head restart nothing is leased).
    pub fn reattach(
        &mut self,
        session: u64,
        worker: &str,
        job: u32,
        attempt: u32,
        now: Instant,
    ) -> Reattach {
        let Some(st) = self.state.get(job as usize).copied() else {
            return Reattach::Dropped;
        };
        match st {
            JobState::Leased => match self.leases.get_mut(&job) {
                Some(l) if l.worker == worker && l.attempt == attempt => {
                    l.session = session;
                    Reattach::Attached
                }
                _ => Reattach::Dropped,
            },
            JobState::Ready => {
                self.state[job as usize] = JobState::Leased;
                let a = &mut self.attempts[job as usize];
                *a = (*a).max(attempt);
                self.leases.insert(
                    job,
                    Lease {
                        session,
                        worker: worker.to_string(),
                        attempt,
                        since: now,
                    },
                );
                Reattach::Attached
            }
            _ => Reattach::Dropped,
        }
    }

    /// A stored result: the job is done; a reference's dependents become ready with its values.
    /// Returns the dependents made ready. Idempotent.
    pub fn complete(&mut self, job: u32, result: &JobResult) -> usize {
        let Some(st) = self.state.get(job as usize).copied() else {
            return 0;
        };
        self.leases.remove(&job);
        if st == JobState::Done {
            return 0;
        }
        match st {
            JobState::Failed => self.counts.failed -= 1,
            JobState::Blocked => self.counts.blocked -= 1,
            _ => {}
        }
        self.state[job as usize] = JobState::Done;
        self.counts.done += 1;
        let mut made = 0;
        if let Some(deps) = self.dependents.get(&job).cloned() {
            self.inherited.insert(job, inherit(result));
            for d in deps {
                if self.state[d as usize] == JobState::Waiting {
                    self.make_ready(d);
                    made += 1;
                }
            }
        }
        made
    }

    /// A job failed: recorded with the reason; its waiting dependents are blocked. Returns the
    /// number blocked. A done job stays done.
    pub fn fail(&mut self, job: u32, reason: &str) -> usize {
        let Some(st) = self.state.get(job as usize).copied() else {
            return 0;
        };
        if matches!(st, JobState::Done | JobState::Failed | JobState::Blocked) {
            return 0;
        }
        self.leases.remove(&job);
        self.state[job as usize] = JobState::Failed;
        self.counts.failed += 1;
        self.failures.push((job, reason.to_string()));
        let mut blocked = 0;
        let mut stack = self.dependents.get(&job).cloned().unwrap_or_default();
        while let Some(d) = stack.pop() {
            if self.state[d as usize] == JobState::Waiting {
                self.state[d as usize] = JobState::Blocked;
                self.counts.blocked += 1;
                self.newly_blocked.push((d, job));
                blocked += 1;
                stack.extend(self.dependents.get(&d).cloned().unwrap_or_default());
            }
        }
        blocked
    }

    /// The jobs blocked since the last call, each with the failed job that blocked it.
    pub fn take_blocked(&mut self) -> Vec<(u32, u32)> {
        std::mem::take(&mut self.newly_blocked)
    }

    /// A worker hands a lease back unstarted (drain): the job is ready again, first in line, and
    /// the attempt does not count.
    pub fn returned(&mut self, job: u32, worker: &str, attempt: u32) -> bool {
        match self.leases.get(&job) {
            Some(l) if l.worker == worker && l.attempt == attempt => {
                self.leases.remove(&job);
                self.state[job as usize] = JobState::Ready;
                self.ready.push_front(job);
                true
            }
            _ => false,
        }
    }

    /// Expires the leases whose session has not been heard from within `ttl` of `now`, and those
    /// held longer than `job_timeout` (a job that hangs on a live worker): the job is ready again
    /// (first in line), or failed after `max_attempts` attempts.
    pub fn expire(&mut self, now: Instant, ttl: Duration, job_timeout: Duration) -> Vec<Expired> {
        let late: Vec<(u32, bool)> = self
            .leases
            .iter()
            .filter_map(|(&j, l)| {
                let silent = self
                    .last_seen
                    .get(&l.session)
                    .is_none_or(|&t| now.saturating_duration_since(t) > ttl);
                let timed_out = now.saturating_duration_since(l.since) > job_timeout;
                (silent || timed_out).then_some((j, timed_out && !silent))
            })
            .collect();
        let mut out = Vec::new();
        let mut late = late;
        late.sort_unstable();
        for (job, timed_out) in late {
            let Some(lease) = self.leases.remove(&job) else {
                continue;
            };
            self.counts.expired += 1;
            let gave_up = self.attempts[job as usize] >= self.max_attempts;
            if gave_up {
                // `fail` expects the job not leased; the state is still Leased here.
                let reason = format!(
                    "no result after {} attempts (the last lease, on worker {}, {})",
                    self.attempts[job as usize],
                    lease.worker,
                    if timed_out {
                        "ran past the job timeout"
                    } else {
                        "expired"
                    }
                );
                self.fail(job, &reason);
            } else {
                self.state[job as usize] = JobState::Ready;
                self.ready.push_front(job);
            }
            out.push(Expired {
                job,
                lease,
                gave_up,
                timed_out,
            });
        }
        out
    }

    /// Forgets a session's liveness record once it has no leases left.
    pub fn forget_session(&mut self, session: u64) {
        if !self.leases.values().any(|l| l.session == session) {
            self.last_seen.remove(&session);
        }
    }
}

/// The values a reference's dependents inherit from its result (report "Inheritance": engine power
/// and engine mass, with the reference's achieved sizing figures).
fn inherit(r: &JobResult) -> (String, Inherited) {
    (r.key.clone(), Inherited::from_result(r))
}

#[cfg(test)]
#[path = "scheduler_tests.rs"]
mod tests;
