//! One display for a whole run: a bar per running job (iterations, rate, ETA,
//! latest test log-likelihood) under an overall bar over all iterations left.
//! Without a terminal the bars stay hidden and each job prints one line when it ends.

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::Duration;

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::executor::Progress;
use super::plan::Job;

pub struct Display {
    multi: MultiProgress,
    overall: ProgressBar,
    jobs: usize,
    done: AtomicUsize,
    failed: AtomicUsize,
}

/// The bar of one running job; reports iterations into the overall bar too.
pub struct JobBar<'a> {
    display: &'a Display,
    bar: ProgressBar,
    last: AtomicU64,
}

/// A short, readable name of a job: id prefix, sweep point and seed index.
pub fn label(job: &Job) -> String {
    let point: Vec<String> = job
        .point
        .iter()
        .map(|(p, v)| format!("{}={v}", p.rsplit('.').next().unwrap_or(p)))
        .collect();
    let point = if point.is_empty() {
        String::new()
    } else {
        format!(" {}", point.join(" "))
    };
    format!("{}{point} seed {}", &job.id[..8], job.seed_index)
}

impl Display {
    /// `iterations`: the iterations of the jobs this run may execute; `jobs`
    /// of the plan, of which `done` are finished already.
    pub fn new(iterations: u64, jobs: usize, done: usize, visible: bool) -> Self {
        let target = if visible {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        };
        let multi = MultiProgress::with_draw_target(target);
        let overall = multi.add(ProgressBar::new(iterations));
        overall.set_style(
            ProgressStyle::with_template(
                "overall {bar:30} {percent:>3}% [{elapsed_precise} < {eta_precise}] {msg}",
            )
            .expect("valid template"),
        );
        overall.enable_steady_tick(Duration::from_millis(500));
        let d = Self {
            multi,
            overall,
            jobs,
            done: AtomicUsize::new(done),
            failed: AtomicUsize::new(0),
        };
        d.update_message();
        d
    }

    /// Counts a job that ended in this run, in the overall bar's message.
    pub fn count(&self, ok: bool) {
        let counter = if ok { &self.done } else { &self.failed };
        counter.fetch_add(1, Ordering::Relaxed);
        self.update_message();
    }

    fn update_message(&self) {
        let (done, failed) = (
            self.done.load(Ordering::Relaxed),
            self.failed.load(Ordering::Relaxed),
        );
        self.overall
            .set_message(format!("{done}/{} jobs done, {failed} failed", self.jobs));
    }

    pub fn start(&self, job: &Job) -> JobBar<'_> {
        let bar = self
            .multi
            .insert_before(&self.overall, ProgressBar::new(job.config.train.iterations));
        bar.set_style(
            ProgressStyle::with_template("{prefix} {bar:20} {pos}/{len} it, ETA {eta} {msg}")
                .expect("valid template"),
        );
        bar.set_prefix(label(job));
        JobBar {
            display: self,
            bar,
            last: AtomicU64::new(0),
        }
    }

    /// Prints a line above the bars (or to stderr when they are hidden).
    pub fn println(&self, line: &str) {
        self.multi.suspend(|| eprintln!("{line}"));
    }

    /// A job that will not run (skipped or failed) no longer counts towards the ETA.
    pub fn forget(&self, iterations: u64) {
        let len = self.overall.length().unwrap_or(0);
        self.overall.set_length(len.saturating_sub(iterations));
    }

    pub fn finish(&self) {
        self.overall.finish_and_clear();
    }
}

impl JobBar<'_> {
    pub fn report(&self, p: Progress) {
        let before = self.last.swap(p.iteration, Ordering::Relaxed);
        self.display.overall.inc(p.iteration.saturating_sub(before));
        self.bar.set_position(p.iteration);
        if let Some(ll) = p.test_ll {
            self.bar.set_message(format!("test LL {ll:.1}"));
        }
    }

    /// Removes the bar; `left` iterations it did not report leave the overall total.
    pub fn done(self) {
        let left = self
            .bar
            .length()
            .unwrap_or(0)
            .saturating_sub(self.last.load(Ordering::Relaxed));
        self.display.forget(left);
        self.bar.finish_and_clear();
        self.display.multi.remove(&self.bar);
    }
}
