//! Demonstrations of any length into skills with the test model (Sec. III-B):
//! each window of a recording is resampled to T steps ("Trajectories are
//! normalized to 200 steps", Sec. III-A), segmented with hard one-hot `z_s` and
//! `z_d` at its mean, and mapped back to the file's times. Windows of all
//! recordings are batched round by round, so 1,000 demonstrations cost a few
//! forward passes of 512 rows, not 1,000.

use super::stream::{keep, next_window, speed_profile, Window};
use super::TrainedRun;
use crate::data::resample::{resample, Recording};
use crate::data::{Standardizer, Trajectory};
use crate::evaluation::Segmentation;

/// What cuts windows of T steps into skills: SKID's test model
/// ([`TrainedRun`]) or a classical peer (`crate::peers::PeerSegmenter`), so
/// both stream long recordings by the same rule and are scored alike.
pub trait Segmenter: Sync {
    /// T: every window is resampled to this many steps.
    fn steps(&self) -> usize;
    fn dim(&self) -> usize;
    /// The training data's standardisation (windows are segmented in its units).
    fn stdz(&self) -> &Standardizer;
    /// p_sigma of Eq. (1), for each segment's reconstruction log-likelihood.
    fn p_sigma(&self) -> f64;
    /// Each window's standardised values (T × D, concatenated over windows)
    /// and its segmentation (canvas in standardised units).
    fn segment_windows(&self, windows: &[Trajectory]) -> (Vec<f32>, Vec<Segmentation>);
}

impl Segmenter for TrainedRun {
    fn steps(&self) -> usize {
        TrainedRun::steps(self)
    }
    fn dim(&self) -> usize {
        TrainedRun::dim(self)
    }
    fn stdz(&self) -> &Standardizer {
        &self.stdz
    }
    fn p_sigma(&self) -> f64 {
        self.cfg.train.p_sigma
    }
    fn segment_windows(&self, windows: &[Trajectory]) -> (Vec<f32>, Vec<Segmentation>) {
        let inputs = self.inputs(windows);
        let segs = self.segment_inputs(&inputs);
        (inputs.x, segs)
    }
}

/// One segment in the file's time units.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    pub start: f64,
    pub end: f64,
    pub skill: usize,
    /// Reconstruction log-likelihood of the segment, nats: the Gaussian of
    /// Eq. (1) with p_sigma over its resampled steps, in standardised units.
    pub log_lik: f64,
    /// The window (0, 1, …) of the recording it was found in.
    pub window: usize,
}

/// One demonstration's segmentation, stitched over its windows.
#[derive(Clone, Debug, PartialEq)]
pub struct Segmented {
    pub id: String,
    /// Contiguous: each segment starts where the one before ends; the first at
    /// the first sample, the last ends at the last.
    pub segments: Vec<Segment>,
    /// The segment (index into `segments`) of every input sample.
    pub sample_segment: Vec<usize>,
    /// The reconstruction at every input sample, data units (`[j * dim + d]`).
    pub reconstruction: Vec<f64>,
    pub windows: usize,
}

impl Segmented {
    /// The skill of every input sample.
    pub fn labels(&self) -> Vec<usize> {
        self.sample_segment
            .iter()
            .map(|&k| self.segments[k].skill)
            .collect()
    }
}

/// A window in progress: which recording, where, and its kept segments so far.
struct Stream<'a> {
    rec: &'a Recording,
    /// Smoothed speed of every sample, where windows may end.
    speed: Vec<f64>,
    t0: f64,
    done: bool,
    segments: Vec<Segment>,
    /// Each window's span and reconstruction (T × D, data units), for the samples.
    canvases: Vec<(Window, Vec<f32>)>,
}

/// Samples the speed profile is smoothed over (a moving average).
const SPEED_SMOOTHING: usize = 5;

/// Segments every recording, windows `window` long in its time units (a
/// recording up to 1.5 windows long is one window).
pub fn segment_recordings(run: &dyn Segmenter, recs: &[Recording], window: f64) -> Vec<Segmented> {
    let mut streams: Vec<Stream> = recs
        .iter()
        .map(|rec| Stream {
            rec,
            speed: speed_profile(&rec.values, rec.dim, &run.stdz().std, SPEED_SMOOTHING),
            t0: rec.times[0],
            done: false,
            segments: Vec::new(),
            canvases: Vec::new(),
        })
        .collect();
    loop {
        let open: Vec<usize> = (0..streams.len()).filter(|&i| !streams[i].done).collect();
        if open.is_empty() {
            break;
        }
        let windows: Vec<Window> = open
            .iter()
            .map(|&i| {
                let s = &streams[i];
                next_window(s.t0, end_of(s.rec), window, &s.rec.times, &s.speed)
            })
            .collect();
        let trajs: Vec<Trajectory> = open
            .iter()
            .zip(&windows)
            .map(|(&i, w)| window_trajectory(streams[i].rec, w, run.steps()))
            .collect();
        let (x_all, segs) = run.segment_windows(&trajs);
        let row = run.steps() * run.dim();
        for (k, (&i, w)) in open.iter().zip(&windows).enumerate() {
            let x = &x_all[k * row..(k + 1) * row];
            advance(run, &mut streams[i], w, &segs[k], x);
        }
    }
    streams.into_iter().map(|s| finish(run, s)).collect()
}

fn end_of(rec: &Recording) -> f64 {
    *rec.times
        .last()
        .expect("a recording has two samples at least")
}

/// The window of `rec` resampled to T steps, data units.
fn window_trajectory(rec: &Recording, w: &Window, steps: usize) -> Trajectory {
    let mut out = Vec::with_capacity(steps * rec.dim);
    resample(
        &rec.times,
        &rec.values,
        rec.dim,
        [w.t0, w.t1],
        steps,
        &mut out,
    );
    Trajectory {
        values: out.iter().map(|&v| v as f32).collect(),
        truth: None,
    }
}

/// Keeps a window's segments by the streaming rule and moves the stream on.
fn advance(run: &dyn Segmenter, s: &mut Stream, w: &Window, seg: &Segmentation, x: &[f32]) {
    let span = w.t1 - w.t0;
    let ends: Vec<f64> = seg
        .segments
        .iter()
        .map(|g| w.t0 + g.1 as f64 * span)
        .collect();
    let (kept, next) = keep(&ends, w);
    // The first iteration is always active (c_0 = 0 < t_eps), so a window has a segment.
    assert!(
        kept > 0 || !s.segments.is_empty(),
        "a window without segments"
    );
    let index = s.canvases.len();
    for (j, g) in seg.segments.iter().take(kept).enumerate() {
        s.segments.push(Segment {
            start: s.segments.last().map_or(w.t0, |p| p.end),
            end: ends[j],
            skill: g.2,
            log_lik: segment_log_lik(run, x, &seg.canvas, g.0, g.1),
            window: index,
        });
    }
    let stop = next.unwrap_or_else(|| end_of(s.rec));
    // The last kept segment runs to where the next window starts (or the end),
    // so the stitched segments cover the recording without gaps.
    if let Some(last) = s.segments.last_mut() {
        last.end = stop;
    }
    s.canvases.push((*w, run.stdz().invert(&seg.canvas)));
    s.t0 = stop;
    s.done = next.is_none();
}

/// Σ over the steps in [a, b) of log N(x | x̃, p_sigma²), constants included.
fn segment_log_lik(run: &dyn Segmenter, x: &[f32], canvas: &[f32], a: f32, b: f32) -> f64 {
    let (steps, dim) = (run.steps(), run.dim());
    let sigma = run.p_sigma();
    let constant = dim as f64 * (sigma.ln() + 0.5 * (2.0 * std::f64::consts::PI).ln());
    let scale = (steps - 1) as f32;
    (0..steps)
        .filter(|&t| (t as f32) >= a * scale && (t as f32) < b * scale)
        .map(|t| {
            let sq: f64 = (0..dim)
                .map(|d| ((x[t * dim + d] - canvas[t * dim + d]) as f64 / sigma).powi(2))
                .sum();
            -0.5 * sq - constant
        })
        .sum()
}

/// Per-sample labels and reconstructions of a finished stream.
fn finish(run: &dyn Segmenter, s: Stream) -> Segmented {
    let (steps, dim) = (run.steps(), run.dim());
    let mut sample_segment = Vec::with_capacity(s.rec.times.len());
    let mut reconstruction = Vec::with_capacity(s.rec.values.len());
    let mut k = 0;
    for &t in &s.rec.times {
        while k + 1 < s.segments.len() && t >= s.segments[k].end {
            k += 1;
        }
        let seg = &s.segments[k];
        sample_segment.push(k);
        let (w, canvas) = &s.canvases[seg.window];
        let f = ((t - w.t0) / (w.t1 - w.t0)).clamp(0.0, 1.0) * (steps - 1) as f64;
        let i = (f.floor() as usize).min(steps - 2);
        let frac = f - i as f64;
        for d in 0..dim {
            let (p, q) = (canvas[i * dim + d] as f64, canvas[(i + 1) * dim + d] as f64);
            reconstruction.push(p + (q - p) * frac);
        }
    }
    Segmented {
        id: s.rec.id.clone(),
        windows: s.canvases.len(),
        segments: s.segments,
        sample_segment,
        reconstruction,
    }
}
