//! Named data sets with the constants that made 1-D learnable (design note,
//! "What a check implementation found", item 5), and the checks that reject
//! impossible data configs.

use super::{DataConfig, DataSource, SyntheticConfig};
use crate::config::ConfigError;

/// Names accepted by [`DataConfig::preset`].
pub const PRESETS: [&str; 2] = ["synthetic-1d", "synthetic-3d"];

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
        let goals = match name {
            "synthetic-1d" => vec![vec![-1.0], vec![0.0], vec![1.0]],
            // Regular tetrahedron: alternate corners of the cube ±1, all 6 distances 2√2.
            "synthetic-3d" => vec![
                vec![1.0, 1.0, 1.0],
                vec![1.0, -1.0, -1.0],
                vec![-1.0, 1.0, -1.0],
                vec![-1.0, -1.0, 1.0],
            ],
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
            source: DataSource::Synthetic(SyntheticConfig::paper(goals)),
        })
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
        }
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
        let mut d_min = f64::INFINITY;
        for (i, a) in self.goals.iter().enumerate() {
            for b in &self.goals[i + 1..] {
                let d2: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
                d_min = d_min.min(d2.sqrt());
            }
        }
        d_min
    }

    /// Checks for trajectories of `steps` steps.
    pub fn validate(&self, steps: usize) -> Result<(), ConfigError> {
        self.validate_goals()?;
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

    fn validate_goals(&self) -> Result<(), ConfigError> {
        let field = "data.source.goals";
        let shown = || format!("{:?}", self.goals);
        if self.goals.len() < 2 {
            return Err(bad(
                field,
                shown(),
                "give at least 2 goals: a skill moves between two",
            ));
        }
        let dim = self.dim();
        if dim == 0 || self.goals.iter().any(|g| g.len() != dim) {
            return Err(bad(
                field,
                shown(),
                "every goal needs the same number (>= 1) of coordinates",
            ));
        }
        if self.goals.iter().flatten().any(|x| !x.is_finite()) {
            return Err(bad(field, shown(), "goal coordinates must be finite"));
        }
        if self.min_goal_distance() <= 0.0 {
            return Err(bad(field, shown(), "goals must be distinct (d_min = 0)"));
        }
        Ok(())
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
        for name in ["hri-2d-standin", "teaching-2d-standin", "synthetic-2d", ""] {
            let e = DataConfig::preset(name).unwrap_err();
            assert_eq!(
                e,
                ConfigError {
                    field: "data.name".into(),
                    value: name.into(),
                    fix: "use one of: synthetic-1d, synthetic-3d".into()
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
