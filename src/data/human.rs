//! Human-like hand movement between goal locations, for the simulated stand-ins of
//! the paper's two recorded data sets (Sec. III, "2D Human-Robot-Interaction" and
//! "2D Teaching"), whose recordings are not public.
//!
//! A movement from goal A to goal B follows a fixed geometric path (a parabola
//! through a random via point beside the straight line) at a speed given by a sum
//! of minimum-jerk submovements (the classical submovement model of human
//! reaching): a primary move that overshoots or undershoots B and a corrective
//! one, and sometimes a hesitation that splits the primary move near B. Between
//! movements the hand rests for a random dwell. A motion tracker samples it at a
//! fixed rate with white noise. `docs/data.md` lists every parameter and its origin.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use super::minjerk;

/// The stand-ins' table layout: goals at the corners of the square ±1 (design
/// note, item 5), in the order of the task graphs in docs/data.md.
pub fn square_corners() -> Vec<Vec<f64>> {
    vec![
        vec![-1.0, -1.0],
        vec![1.0, -1.0],
        vec![1.0, 1.0],
        vec![-1.0, 1.0],
    ]
}

/// Parameters of the simulated person and tracker. Lengths are fractions of d_min
/// (the smallest distance between goals) or of the movement's own length; times are
/// seconds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HumanVariation {
    /// Tracker sampling rate in Hz.
    pub sample_rate: f64,
    /// Median duration of a movement of length d_min (s); longer ones take
    /// sqrt(length / d_min) times as long.
    pub duration: f64,
    /// Log-normal sigma of each movement's duration.
    pub duration_spread: f64,
    /// Log-normal sigma of the tempo of one execution or demonstration (all its
    /// movements and dwells).
    pub tempo_spread: f64,
    /// Rest at each goal, U(lo, hi) seconds.
    pub dwell: [f64; 2],
    /// Std of where the hand stops around a goal, fraction of d_min, per visit.
    pub placement_std: f64,
    /// Std of the via point's offset from the straight line, fraction of the movement length.
    pub via_std: f64,
    /// Mean and std of the primary move's overshoot, fraction of the movement length
    /// (negative draws undershoot); a corrective submovement removes it.
    pub overshoot: [f64; 2],
    /// Chance that a movement hesitates before its goal.
    pub hesitation_probability: f64,
    /// Where a hesitation happens, U(lo, hi) fraction of the way.
    pub hesitation_at: [f64; 2],
    /// Gap between the two parts of a hesitating move, U(lo, hi) seconds; a
    /// negative gap overlaps them, so the hand slows instead of stopping.
    pub hesitation_pause: [f64; 2],
    /// Std of the tracker's white noise per sample and coordinate, fraction of d_min.
    pub tracking_std: f64,
}

/// The corrective submovement starts this far into the previous one (fraction of
/// its duration) and lasts U(lo, hi) of the primary's duration.
const CORRECTION_START: f64 = 0.85;
const CORRECTION_LENGTH: [f64; 2] = [0.2, 0.35];
/// The second part of a hesitating move lasts this fraction of the primary's duration.
const HESITATION_REST_LENGTH: f64 = 0.6;

impl HumanVariation {
    /// The HRI stand-in's person: the paper calls that data set the noisiest and
    /// most variable, so tracking noise and path spread are larger than in teaching.
    pub fn hri() -> Self {
        Self {
            sample_rate: 50.0,
            duration: 0.8,
            duration_spread: 0.2,
            tempo_spread: 0.1,
            dwell: [0.3, 0.9],
            placement_std: 0.05,
            via_std: 0.1,
            overshoot: [0.04, 0.04],
            hesitation_probability: 0.25,
            hesitation_at: [0.75, 0.9],
            hesitation_pause: [-0.05, 0.25],
            tracking_std: 0.01,
        }
    }

    /// The teaching stand-in's person: grasping and releasing a box takes longer
    /// than touching a place, the wrist tracker is steadier.
    pub fn teaching() -> Self {
        Self {
            dwell: [0.4, 1.0],
            via_std: 0.08,
            tracking_std: 0.005,
            ..Self::hri()
        }
    }
}

/// One minimum-jerk submovement of the phase: `amp · p((t − start) / length)`.
#[derive(Clone, Copy, Debug)]
struct Sub {
    start: f64,
    length: f64,
    amp: f64,
}

impl Sub {
    fn end(&self) -> f64 {
        self.start + self.length
    }
}

/// One movement: the path from `from` to `to` bulging by `via` (at its middle),
/// travelled with the phase Σ subs (0 before, 1 after).
#[derive(Clone, Debug)]
struct Movement {
    from: Vec<f64>,
    to: Vec<f64>,
    via: Vec<f64>,
    subs: Vec<Sub>,
}

impl Movement {
    /// A hesitating move has three submovements (two parts and the
    /// correction), any other two (`movement`).
    fn hesitates(&self) -> bool {
        self.subs.len() == 3
    }

    fn start(&self) -> f64 {
        self.subs[0].start
    }

    fn end(&self) -> f64 {
        self.subs.iter().map(Sub::end).fold(f64::MIN, f64::max)
    }

    fn phase(&self, t: f64) -> f64 {
        self.subs
            .iter()
            .map(|s| s.amp * minjerk::profile(((t - s.start) / s.length).clamp(0.0, 1.0)))
            .sum()
    }

    /// Position at time t: along the line by the phase, beside it by the parabola
    /// 4φ(1 − φ), so the via offset is reached half way (and undone by φ = 1).
    fn position(&self, t: f64, out: &mut [f64]) {
        let phi = self.phase(t);
        let bump = 4.0 * phi * (1.0 - phi);
        for (d, x) in out.iter_mut().enumerate() {
            *x = self.from[d] + (self.to[d] - self.from[d]) * phi + self.via[d] * bump;
        }
    }
}

/// A simulated, tracked hand: samples at `sample_rate`, `values[j * dim + d]`, and
/// the mid-dwell time of every goal visit (where the ground truth puts boundaries).
#[derive(Clone, Debug)]
pub struct Performance {
    pub dim: usize,
    pub times: Vec<f64>,
    pub values: Vec<f64>,
    /// Goal index of each visit, in order.
    pub goals: Vec<usize>,
    /// Middle of the rest at each visit (s).
    pub visit_times: Vec<f64>,
    /// The rest at each visit, `[start, end]` (s): no submovement is under way
    /// in it, so the hand holds still up to the tracker's noise.
    pub rests: Vec<[f64; 2]>,
    /// Per movement (visit k to k + 1): whether it hesitated before its goal.
    pub hesitated: Vec<bool>,
}

/// Simulates one person moving through the goal sequence `visits` (indices into
/// `goals`): rest at the first goal, then move, rest, move, ... and rest at the last.
/// `edge_dwell` overrides the first and last rest (a recording that starts and ends
/// mid-rest); `slowdown(k)` scales movement k's duration (e.g. carrying a box).
pub fn perform(
    rng: &mut Pcg64,
    human: &HumanVariation,
    goals: &[Vec<f64>],
    visits: &[usize],
    edge_dwell: Option<[f64; 2]>,
    slowdown: impl Fn(usize) -> f64,
) -> Performance {
    let dim = goals[0].len();
    let d_min = super::min_distance(goals);
    let tempo = log_normal(rng, human.tempo_spread);
    let places: Vec<Vec<f64>> = visits
        .iter()
        .map(|&g| jitter(rng, &goals[g], human.placement_std * d_min))
        .collect();
    let last = visits.len() - 1;
    let dwell = |rng: &mut Pcg64, k: usize| {
        let range = match edge_dwell {
            Some(r) if k == 0 || k == last => r,
            _ => human.dwell,
        };
        tempo * uniform(rng, range)
    };
    let mut moves = Vec::with_capacity(last);
    let mut visit_times = Vec::with_capacity(visits.len());
    let mut rests = Vec::with_capacity(visits.len());
    let first = dwell(rng, 0);
    visit_times.push(0.5 * first);
    rests.push([0.0, first]);
    let mut t = first;
    for k in 0..last {
        let length = tempo * slowdown(k);
        let m = movement(rng, human, &places[k], &places[k + 1], t, length, d_min);
        let rest = dwell(rng, k + 1);
        visit_times.push(m.end() + 0.5 * rest);
        rests.push([m.end(), m.end() + rest]);
        t = m.end() + rest;
        moves.push(m);
    }
    let (times, values) = track(rng, human, &places[0], &moves, t, d_min);
    Performance {
        dim,
        times,
        values,
        goals: visits.to_vec(),
        visit_times,
        rests,
        hesitated: moves.iter().map(Movement::hesitates).collect(),
    }
}

/// One movement from `a` to `b` starting at `start`; `scale` multiplies its duration.
fn movement(
    rng: &mut Pcg64,
    human: &HumanVariation,
    a: &[f64],
    b: &[f64],
    start: f64,
    scale: f64,
    d_min: f64,
) -> Movement {
    let length = distance(a, b);
    let primary =
        scale * human.duration * (length / d_min).sqrt() * log_normal(rng, human.duration_spread);
    let over = human.overshoot[0] + human.overshoot[1] * normal(rng);
    let mut subs = Vec::with_capacity(3);
    if rng.gen::<f64>() < human.hesitation_probability {
        let at = uniform(rng, human.hesitation_at);
        let first = Sub {
            start,
            length: primary,
            amp: at,
        };
        let gap = uniform(rng, human.hesitation_pause);
        let rest_length = HESITATION_REST_LENGTH * primary;
        subs.push(first);
        subs.push(Sub {
            start: (first.end() + gap).max(start + 0.5 * primary),
            length: rest_length,
            amp: 1.0 + over - at,
        });
    } else {
        subs.push(Sub {
            start,
            length: primary,
            amp: 1.0 + over,
        });
    }
    let prev = *subs.last().expect("one submovement at least");
    subs.push(Sub {
        start: prev.start + CORRECTION_START * prev.length,
        length: primary * uniform(rng, CORRECTION_LENGTH),
        amp: -over,
    });
    Movement {
        from: a.to_vec(),
        to: b.to_vec(),
        via: via_offset(rng, a, b, human.via_std * length),
        subs,
    }
}

/// A random offset perpendicular to b − a with std `std` (zero in 1-D).
fn via_offset(rng: &mut Pcg64, a: &[f64], b: &[f64], std: f64) -> Vec<f64> {
    let dir: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
    let norm2: f64 = dir.iter().map(|x| x * x).sum();
    let mut v: Vec<f64> = dir.iter().map(|_| normal(rng)).collect();
    let along: f64 = v.iter().zip(&dir).map(|(x, y)| x * y).sum::<f64>() / norm2;
    v.iter_mut().zip(&dir).for_each(|(x, y)| *x -= along * y);
    let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if n < 1e-12 {
        return vec![0.0; dir.len()];
    }
    let size = std * normal(rng);
    v.iter().map(|x| x / n * size).collect()
}

/// Samples the hand from t = 0 to `end` at the tracker rate, with tracker noise.
fn track(
    rng: &mut Pcg64,
    human: &HumanVariation,
    start: &[f64],
    moves: &[Movement],
    end: f64,
    d_min: f64,
) -> (Vec<f64>, Vec<f64>) {
    let dim = start.len();
    let n = (end * human.sample_rate).floor() as usize + 1;
    let noise = human.tracking_std * d_min;
    let mut values = vec![0.0; n * dim];
    let mut times = Vec::with_capacity(n);
    let mut k = 0;
    for (j, row) in values.chunks_exact_mut(dim).enumerate() {
        let t = j as f64 / human.sample_rate;
        times.push(t);
        // The movement under way, or the last one begun (resting at its goal).
        while k + 1 < moves.len() && t >= moves[k + 1].start() {
            k += 1;
        }
        match moves.get(k) {
            Some(m) if t >= m.start() => m.position(t, row),
            _ => row.copy_from_slice(start),
        }
        row.iter_mut().for_each(|x| *x += noise * normal(rng));
    }
    (times, values)
}

fn jitter(rng: &mut Pcg64, x: &[f64], std: f64) -> Vec<f64> {
    x.iter().map(|v| v + std * normal(rng)).collect()
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn normal(rng: &mut Pcg64) -> f64 {
    StandardNormal.sample(rng)
}

fn log_normal(rng: &mut Pcg64, sigma: f64) -> f64 {
    (sigma * normal(rng)).exp()
}

/// U(lo, hi), also for lo = hi.
fn uniform(rng: &mut Pcg64, [lo, hi]: [f64; 2]) -> f64 {
    lo + (hi - lo) * rng.gen::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn square() -> Vec<Vec<f64>> {
        square_corners()
    }

    #[test]
    fn the_hand_rests_at_every_visited_goal() {
        let mut human = HumanVariation::hri();
        human.tracking_std = 0.0;
        let goals = square();
        let mut rng = Pcg64::seed_from_u64(1);
        let p = perform(&mut rng, &human, &goals, &[0, 1, 2, 1, 3], None, |_| 1.0);
        assert_eq!(p.visit_times.len(), 5);
        assert!(p.visit_times.windows(2).all(|w| w[0] < w[1]));
        for (&g, &t) in p.goals.iter().zip(&p.visit_times) {
            let j = (t * human.sample_rate).round() as usize;
            let x = &p.values[j * 2..j * 2 + 2];
            let err = distance(x, &goals[g]);
            // Placement noise is 0.05 d_min = 0.1: 5 sigma in 2-D.
            assert!(err < 0.5, "visit of goal {g} at {t}s is {err} away");
        }
    }

    #[test]
    fn movements_take_human_times_and_stay_near_the_goal_square() {
        let human = HumanVariation::teaching();
        let mut rng = Pcg64::seed_from_u64(2);
        let p = perform(
            &mut rng,
            &human,
            &square(),
            &[0, 2, 3],
            Some([0.1, 0.4]),
            |_| 1.2,
        );
        let total = p.times.last().unwrap();
        assert!((1.5..8.0).contains(total), "total {total}s");
        assert!(p.values.iter().all(|x| x.abs() < 2.0));
    }
}
