//! Named data sets with the constants that made 1-D learnable (design note,
//! "What a check implementation found", item 5), the stand-ins of the two recorded
//! data sets, and the checks that reject impossible data configs.

use std::path::Path;

use super::{
    min_distance, CsvConfig, CutUnit, CutsConfig, DataConfig, DataSource, HriConfig,
    HumanVariation, SyntheticConfig, TeachingConfig,
};
use crate::config::ConfigError;

/// Names accepted by [`DataConfig::preset`]; the stand-ins say so in their names.
pub const PRESETS: [&str; 5] = [
    "synthetic-1d",
    "synthetic-3d",
    "hri-2d-standin",
    "teaching-2d-standin",
    "mocap6",
];

/// The converted CMU mocap6 recordings (`experiments/data/mocap6/SOURCE.md`),
/// relative to the repository root, the working directory of the harness.
pub const MOCAP6_CSV: &str = "experiments/data/mocap6/mocap6.csv";

/// T of the paper (Sec. III-A).
const STEPS: usize = 200;

fn bad(field: &str, value: impl std::fmt::Display, fix: &str) -> ConfigError {
    ConfigError {
        field: field.into(),
        value: value.to_string(),
        fix: fix.into(),
    }
}

impl DataConfig {
    /// The named data set with data seed 0.
    pub fn preset(name: &str) -> Result<Self, ConfigError> {
        let source = match name {
            "synthetic-1d" => DataSource::Synthetic(SyntheticConfig::paper(vec![
                vec![-1.0],
                vec![0.0],
                vec![1.0],
            ])),
            // Regular tetrahedron: alternate corners of the cube ±1, all 6 distances 2√2.
            "synthetic-3d" => DataSource::Synthetic(SyntheticConfig::paper(vec![
                vec![1.0, 1.0, 1.0],
                vec![1.0, -1.0, -1.0],
                vec![-1.0, 1.0, -1.0],
                vec![-1.0, -1.0, 1.0],
            ])),
            "hri-2d-standin" => DataSource::HriStandin(HriConfig::paper()),
            "teaching-2d-standin" => DataSource::TeachingStandin(TeachingConfig::paper()),
            "mocap6" => DataSource::Csv(CsvConfig::mocap6()),
            _ => {
                return Err(bad(
                    "data.name",
                    name,
                    &format!("use one of: {}", PRESETS.join(", ")),
                ))
            }
        };
        Ok(Self {
            name: name.into(),
            seed: 0,
            steps: STEPS,
            source,
        })
    }

    /// The recordings in the CSV file `path`, named `csv:<file stem>`, prepared with
    /// [`CsvConfig::new`]'s defaults (T = 200, no augmentation).
    pub fn recordings(path: &str) -> Self {
        let stem = Path::new(path)
            .file_stem()
            .map_or(path.into(), |s| s.to_string_lossy());
        Self {
            name: format!("csv:{stem}"),
            seed: 0,
            steps: STEPS,
            source: DataSource::Csv(CsvConfig::new(path)),
        }
    }

    /// Rejects values no generator can use, naming the field and the fix.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.steps < 10 {
            return Err(bad(
                "data.steps",
                self.steps,
                "use at least 10 steps per trajectory (the paper uses 200)",
            ));
        }
        match &self.source {
            DataSource::Synthetic(s) => s.validate(self.steps),
            DataSource::HriStandin(h) => h.validate(),
            DataSource::TeachingStandin(t) => t.validate(),
            DataSource::Csv(c) => c.validate(),
        }
    }
}

/// `v` must be finite and >= 0.
fn non_negative(field: &str, v: f64, what: &str) -> Result<(), ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(bad(field, v, &format!("must be a finite {what} >= 0")))
    }
}

/// `v` must be finite and > 0.
fn positive(field: &str, v: f64, what: &str) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad(field, v, &format!("must be a finite {what} > 0")))
    }
}

/// A [lo, hi] range with min <= lo <= hi, both finite.
fn range(field: &str, [lo, hi]: [f64; 2], min: f64, example: &str) -> Result<(), ConfigError> {
    if lo.is_finite() && hi.is_finite() && min <= lo && lo <= hi {
        Ok(())
    } else {
        Err(bad(
            field,
            format!("[{lo}, {hi}]"),
            &format!("need finite {min} <= lo <= hi, e.g. {example}"),
        ))
    }
}

fn at_least(field: &str, v: usize, min: usize, fix: &str) -> Result<(), ConfigError> {
    if v >= min {
        Ok(())
    } else {
        Err(bad(field, v, fix))
    }
}

/// At least 2 distinct, finite goals of one dimension >= 1.
fn validate_goals(field: &str, goals: &[Vec<f64>]) -> Result<(), ConfigError> {
    let shown = || format!("{goals:?}");
    if goals.len() < 2 {
        return Err(bad(
            field,
            shown(),
            "give at least 2 goals: a skill moves between two",
        ));
    }
    let dim = goals[0].len();
    if dim == 0 || goals.iter().any(|g| g.len() != dim) {
        return Err(bad(
            field,
            shown(),
            "every goal needs the same number (>= 1) of coordinates",
        ));
    }
    if goals.iter().flatten().any(|x| !x.is_finite()) {
        return Err(bad(field, shown(), "goal coordinates must be finite"));
    }
    if min_distance(goals) <= 0.0 {
        return Err(bad(field, shown(), "goals must be distinct (d_min = 0)"));
    }
    Ok(())
}

impl HumanVariation {
    /// Checks under `prefix` (e.g. `data.source.human`).
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        let f = |name: &str| format!("{prefix}.{name}");
        positive(&f("sample_rate"), self.sample_rate, "rate in Hz")?;
        if !(self.duration.is_finite() && self.duration >= 0.1) {
            return Err(bad(
                &f("duration"),
                self.duration,
                "a human movement lasts at least 0.1 s; use e.g. 0.8",
            ));
        }
        for (name, v) in [
            ("duration_spread", self.duration_spread),
            ("tempo_spread", self.tempo_spread),
            ("placement_std", self.placement_std),
            ("via_std", self.via_std),
            ("tracking_std", self.tracking_std),
        ] {
            non_negative(&f(name), v, "spread")?;
        }
        range(&f("dwell"), self.dwell, 0.0, "[0.3, 0.9]")?;
        let [mean, std] = self.overshoot;
        if !(mean.is_finite() && mean.abs() < 0.5 && std.is_finite() && std >= 0.0) {
            return Err(bad(
                &f("overshoot"),
                format!("[{mean}, {std}]"),
                "give [mean, std] with |mean| < 0.5 and std >= 0, e.g. [0.04, 0.04]",
            ));
        }
        let p = self.hesitation_probability;
        if !(0.0..=1.0).contains(&p) {
            return Err(bad(
                &f("hesitation_probability"),
                p,
                "a probability in [0, 1]",
            ));
        }
        range(&f("hesitation_at"), self.hesitation_at, 0.0, "[0.75, 0.9]")?;
        if self.hesitation_at[1] >= 1.0 {
            return Err(bad(
                &f("hesitation_at"),
                self.hesitation_at[1],
                "a hesitation happens before the goal: keep hi < 1",
            ));
        }
        range(
            &f("hesitation_pause"),
            self.hesitation_pause,
            f64::MIN,
            "[-0.05, 0.25]",
        )
    }
}

impl HriConfig {
    pub fn validate(&self) -> Result<(), ConfigError> {
        validate_goals("data.source.goals", &self.goals)?;
        let g = self.goals.len();
        let task = &self.task;
        let wraps = task.len() >= 2
            && task
                .iter()
                .zip(task.iter().cycle().skip(1))
                .all(|(a, b)| a != b);
        if !wraps || task.iter().any(|&k| k >= g) {
            return Err(bad("data.source.task", format!("{task:?}"), &format!("list >= 2 goal indices below {g}, none equal to the next (the last moves on to the first)")));
        }
        at_least(
            "data.source.cycles",
            self.cycles,
            1,
            "an execution runs the task at least once",
        )?;
        at_least(
            "data.source.executions",
            self.executions,
            1,
            "cut from at least 1 execution",
        )?;
        at_least("data.source.cuts", self.cuts, 1, "make at least 1 cut")?;
        at_least(
            "data.source.train_trajectories",
            self.train_trajectories,
            1,
            "make at least 1 training trajectory",
        )?;
        if self.test_trajectories > 0 {
            at_least(
                "data.source.test_cuts",
                self.test_cuts,
                1,
                "a test set needs at least 1 cut",
            )?;
        }
        let visits = self.cycles * task.len() + 1;
        let [lo, hi] = self.goals_per_cut;
        if !(2 <= lo && lo <= hi && hi <= visits) {
            return Err(bad(
                "data.source.goals_per_cut",
                format!("[{lo}, {hi}]"),
                &format!("need 2 <= lo <= hi <= {visits} (the goal visits of one execution)"),
            ));
        }
        non_negative(
            "data.source.augmentation_std",
            self.augmentation_std,
            "fraction of d_min",
        )?;
        self.human.validate("data.source.human")
    }
}

impl TeachingConfig {
    pub fn validate(&self) -> Result<(), ConfigError> {
        validate_goals("data.source.goals", &self.goals)?;
        let mut sorted = self.boxes.clone();
        sorted.sort_unstable();
        sorted.dedup();
        if self.boxes.is_empty() || self.boxes.contains(&0) || sorted.len() != self.boxes.len() {
            return Err(bad(
                "data.source.boxes",
                format!("{:?}", self.boxes),
                "list distinct box counts >= 1, e.g. [1, 2, 3]",
            ));
        }
        let counts = self.boxes.len();
        at_least(
            "data.source.demonstrations",
            self.demonstrations,
            counts,
            "simulate at least one demonstration per box count",
        )?;
        at_least(
            "data.source.train_per_count",
            self.train_per_count,
            1,
            "make at least 1 training trajectory per box count",
        )?;
        if self.test_per_count > 0 && self.test_demonstrations != 0 {
            at_least(
                "data.source.test_demonstrations",
                self.test_demonstrations,
                counts,
                "a test set needs one held-out demonstration per box count, or 0 to augment the training demonstrations",
            )?;
        }
        positive("data.source.carry_slowdown", self.carry_slowdown, "factor")?;
        range("data.source.edge_dwell", self.edge_dwell, 0.0, "[0.1, 0.4]")?;
        non_negative(
            "data.source.augmentation_std",
            self.augmentation_std,
            "fraction of d_min",
        )?;
        self.human.validate("data.source.human")
    }
}

impl CsvConfig {
    /// mocap6 (docs/mocap6.md): random cuts of 5 to 10 s (1 to 4 exercise
    /// segments, mostly 2 or 3) from all 6 sequences for training, augmented
    /// to 10,000; the test cuts come from the same 6 sequences, as the
    /// unsupervised literature evaluates on the sequences it fits.
    pub fn mocap6() -> Self {
        Self {
            path: MOCAP6_CSV.into(),
            test_fraction: 0.0,
            train_trajectories: Some(10_000),
            test_trajectories: None,
            augmentation_std: 0.3,
            cuts: Some(CutsConfig {
                count: 2_000,
                test_count: Some(200),
                length: [5.0, 10.0],
                unit: CutUnit::Time,
            }),
        }
    }

    /// Checks the fields and that the file exists; its contents are checked when it is read.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !Path::new(&self.path).is_file() {
            return Err(bad(
                "data.source.path",
                &self.path,
                "no such file; give the CSV's path relative to the working directory",
            ));
        }
        let f = self.test_fraction;
        if !(f > 0.0 && f < 1.0) && f != 0.0 {
            return Err(bad(
                "data.source.test_fraction",
                f,
                "hold out a fraction in (0, 1) of the demonstrations, e.g. 0.1 (or 0 with cuts.test_count: test cuts from the training recordings)",
            ));
        }
        if let Some(cuts) = &self.cuts {
            cuts.validate()?;
        }
        let test_cuts = self.cuts.as_ref().is_some_and(|c| c.test_count.is_some());
        if f == 0.0 && !test_cuts {
            return Err(bad(
                "data.source.test_fraction",
                f,
                "holding out no demonstration needs test cuts from the training recordings: add cuts.test_count, or hold out a fraction in (0, 1), e.g. 0.1",
            ));
        }
        for (field, n) in [
            ("data.source.train_trajectories", self.train_trajectories),
            ("data.source.test_trajectories", self.test_trajectories),
        ] {
            if n == Some(0) {
                return Err(bad(
                    field,
                    0,
                    "give at least 1, or leave it out to use the demonstrations unaugmented",
                ));
            }
        }
        non_negative(
            "data.source.augmentation_std",
            self.augmentation_std,
            "std in the file's units",
        )?;
        if self.augmentation_std > 0.0
            && self.train_trajectories.is_none()
            && self.test_trajectories.is_none()
        {
            return Err(bad("data.source.augmentation_std", self.augmentation_std, "augmentation needs train_trajectories (and test_trajectories) to say how many copies to make"));
        }
        Ok(())
    }
}

impl SyntheticConfig {
    /// Sec. III counts (10,000 train per skill count, 1,000 test) with the noise,
    /// duration and augmentation constants of design-note item 5.
    pub fn paper(goals: Vec<Vec<f64>>) -> Self {
        Self {
            goals,
            goal_noise: 0.05,
            duration_range: [0.7, 1.3],
            augmentation_std: 0.05,
            skills_per_trajectory: vec![1, 2, 3],
            train_per_count: 10_000,
            test_per_count: 1_000,
        }
    }

    /// D, the dimension of the goals (of the first goal; `validate` checks the rest).
    pub fn dim(&self) -> usize {
        self.goals.first().map_or(0, Vec::len)
    }

    /// d_min: the smallest Euclidean distance between two goals.
    pub fn min_goal_distance(&self) -> f64 {
        min_distance(&self.goals)
    }

    /// Checks for trajectories of `steps` steps.
    pub fn validate(&self, steps: usize) -> Result<(), ConfigError> {
        validate_goals("data.source.goals", &self.goals)?;
        for (field, v) in [
            ("data.source.goal_noise", self.goal_noise),
            ("data.source.augmentation_std", self.augmentation_std),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(field, v, "must be a finite fraction of d_min >= 0"));
            }
        }
        let [lo, hi] = self.duration_range;
        if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo <= hi) {
            return Err(bad(
                "data.source.duration_range",
                format!("[{lo}, {hi}]"),
                "need finite 0 < lo <= hi, e.g. [0.7, 1.3]",
            ));
        }
        self.validate_counts()?;
        self.validate_shortest_segment(steps)
    }

    fn validate_counts(&self) -> Result<(), ConfigError> {
        let counts = &self.skills_per_trajectory;
        let mut sorted = counts.clone();
        sorted.sort_unstable();
        sorted.dedup();
        if counts.is_empty() || counts.contains(&0) || sorted.len() != counts.len() {
            return Err(bad(
                "data.source.skills_per_trajectory",
                format!("{counts:?}"),
                "list distinct skill counts >= 1, e.g. [1, 2, 3]",
            ));
        }
        if self.train_per_count == 0 {
            return Err(bad(
                "data.source.train_per_count",
                0,
                "generate at least 1 training trajectory per skill count",
            ));
        }
        Ok(())
    }

    /// Ground-truth boundaries must be distinct steps inside (0, T − 1): the shortest
    /// possible segment (one at `lo` among n − 1 at `hi`) must span at least 2 steps.
    fn validate_shortest_segment(&self, steps: usize) -> Result<(), ConfigError> {
        let n = *self
            .skills_per_trajectory
            .iter()
            .max()
            .expect("validated non-empty");
        let [lo, hi] = self.duration_range;
        let shortest = (steps - 1) as f64 * lo / (lo + (n - 1) as f64 * hi);
        if shortest < 2.0 {
            let fix = format!("the shortest of {n} segments spans {shortest:.2} steps; raise data.steps or narrow duration_range");
            return Err(bad("data.steps", steps, &fix));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field_of(edit: impl FnOnce(&mut DataConfig)) -> String {
        let mut cfg = DataConfig::preset("synthetic-1d").unwrap();
        edit(&mut cfg);
        cfg.validate()
            .expect_err("validate accepted a bad config")
            .field
    }

    fn syn(cfg: &mut DataConfig) -> &mut SyntheticConfig {
        cfg.synthetic_mut().unwrap()
    }

    #[test]
    fn presets_hold_the_design_constants() {
        let one = DataConfig::preset("synthetic-1d").unwrap();
        one.validate().unwrap();
        assert_eq!((one.steps, one.seed), (200, 0));
        let three = DataConfig::preset("synthetic-3d").unwrap();
        three.validate().unwrap();
        let s = three.synthetic().unwrap();
        assert_eq!(s.dim(), 3);
        // Regular: all six edges have the same length 2√2.
        assert!((s.min_goal_distance() - 8f64.sqrt()).abs() < 1e-12);
        let longest = s
            .goals
            .iter()
            .flat_map(|a| {
                s.goals.iter().map(move |b| {
                    a.iter()
                        .zip(b)
                        .map(|(x, y)| (x - y).powi(2))
                        .sum::<f64>()
                        .sqrt()
                })
            })
            .fold(0.0, f64::max);
        assert!((longest - 8f64.sqrt()).abs() < 1e-12);
        assert_eq!(
            (
                s.train_per_count,
                s.test_per_count,
                s.skills_per_trajectory.clone()
            ),
            (10_000, 1_000, vec![1, 2, 3])
        );
    }

    #[test]
    fn unknown_names_list_the_presets() {
        for name in ["hri-2d", "teaching", "synthetic-2d", ""] {
            let e = DataConfig::preset(name).unwrap_err();
            assert_eq!(
                e,
                ConfigError {
                    field: "data.name".into(),
                    value: name.into(),
                    fix: "use one of: synthetic-1d, synthetic-3d, hri-2d-standin, teaching-2d-standin, mocap6".into()
                }
            );
        }
    }

    #[test]
    fn validate_rejects_each_bad_case_with_its_field() {
        let goals = "data.source.goals";
        assert_eq!(field_of(|c| syn(c).goals.truncate(1)), goals);
        assert_eq!(field_of(|c| syn(c).goals[1] = vec![0.0, 0.0]), goals);
        assert_eq!(field_of(|c| syn(c).goals[2] = vec![-1.0]), goals);
        assert_eq!(field_of(|c| syn(c).goals[0] = vec![f64::NAN]), goals);
        assert_eq!(field_of(|c| syn(c).goals = vec![vec![], vec![]]), goals);
        assert_eq!(field_of(|c| c.steps = 9), "data.steps");
        let counts = "data.source.skills_per_trajectory";
        assert_eq!(field_of(|c| syn(c).skills_per_trajectory.clear()), counts);
        assert_eq!(
            field_of(|c| syn(c).skills_per_trajectory = vec![0, 1]),
            counts
        );
        assert_eq!(
            field_of(|c| syn(c).skills_per_trajectory = vec![2, 2]),
            counts
        );
        let durations = "data.source.duration_range";
        for range in [
            [0.0, 1.0],
            [-0.5, 1.0],
            [1.3, 0.7],
            [0.7, f64::INFINITY],
            [f64::NAN, 1.0],
        ] {
            assert_eq!(
                field_of(|c| syn(c).duration_range = range),
                durations,
                "{range:?}"
            );
        }
        assert_eq!(
            field_of(|c| syn(c).goal_noise = -0.1),
            "data.source.goal_noise"
        );
        assert_eq!(
            field_of(|c| syn(c).goal_noise = f64::NAN),
            "data.source.goal_noise"
        );
        assert_eq!(
            field_of(|c| syn(c).augmentation_std = -1e-3),
            "data.source.augmentation_std"
        );
        assert_eq!(
            field_of(|c| syn(c).augmentation_std = f64::INFINITY),
            "data.source.augmentation_std"
        );
        assert_eq!(
            field_of(|c| syn(c).train_per_count = 0),
            "data.source.train_per_count"
        );
        // 30 skills in 200 steps with durations up to 10:1 leave a segment under 2 steps.
        assert_eq!(
            field_of(|c| {
                syn(c).skills_per_trajectory = vec![30];
                syn(c).duration_range = [0.1, 1.0];
            }),
            "data.steps"
        );
    }

    #[test]
    fn edge_values_are_accepted() {
        let mut cfg = DataConfig::preset("synthetic-1d").unwrap();
        cfg.steps = 10;
        let s = syn(&mut cfg);
        s.skills_per_trajectory = vec![1, 2];
        s.duration_range = [1.0, 1.0];
        s.goal_noise = 0.0;
        s.augmentation_std = 0.0;
        s.test_per_count = 0;
        cfg.validate().unwrap();
    }
}
