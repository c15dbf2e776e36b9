//! Training subsets selected by ground truth, for the continuous-learning study
//! (paper Sec. III-C, Fig. additional_evals B: the skills shown during training grow
//! from 2 to 4 to 6).

use super::{Dataset, GroundTruth};

impl GroundTruth {
    /// True if every segment's skill is in `allowed`.
    pub fn uses_only(&self, allowed: &[usize]) -> bool {
        self.skills.iter().all(|s| allowed.contains(s))
    }
}

impl Dataset {
    /// A copy whose training split keeps only trajectories whose ground truth
    /// satisfies `keep`; trajectories without ground truth are dropped, since the
    /// rule cannot be checked. The test split is kept whole.
    pub fn filter_train(&self, keep: impl Fn(&GroundTruth) -> bool) -> Dataset {
        let train = self
            .train
            .iter()
            .filter(|t| t.truth.as_ref().is_some_and(&keep))
            .cloned()
            .collect();
        Dataset {
            name: self.name.clone(),
            dim: self.dim,
            steps: self.steps,
            train,
            test: self.test.clone(),
            goal_positions: self.goal_positions.clone(),
            true_skills: self.true_skills,
            task_skills: self.task_skills.clone(),
            demo_duration: self.demo_duration,
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::data::{generate, DataConfig};

    #[test]
    fn filter_keeps_only_allowed_skills() {
        let mut cfg = DataConfig::preset("synthetic-1d").unwrap();
        let s = cfg.synthetic_mut().unwrap();
        (s.train_per_count, s.test_per_count) = (50, 4);
        let data = generate(&cfg).unwrap();
        let allowed = [0, 3];
        let sub = data.filter_train(|gt| gt.uses_only(&allowed));
        assert!(!sub.train.is_empty() && sub.train.len() < data.train.len());
        assert!(sub.train.iter().all(|t| t
            .truth
            .as_ref()
            .unwrap()
            .skills
            .iter()
            .all(|s| allowed.contains(s))));
        let kept = data
            .train
            .iter()
            .filter(|t| t.truth.as_ref().unwrap().uses_only(&allowed))
            .count();
        assert_eq!(sub.train.len(), kept);
        assert_eq!(sub.test, data.test);
    }
}
