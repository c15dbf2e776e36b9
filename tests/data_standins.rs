//! The ground truth of every data set against its recipe (issue 5): skill counts per
//! trajectory, transitions inside the task graph, and 6, 12, 5 and 12 distinct
//! skills for synthetic-1d, synthetic-3d, hri-2d-standin and teaching-2d-standin.

use std::collections::BTreeSet;

use skid::config::RunConfig;
use skid::data::{
    generate, skill_id, DataConfig, DataSource, Dataset, GroundTruth, HriConfig, TeachingConfig,
    Trajectory,
};

/// The preset at a size a test generates in well under a second.
fn small(name: &str) -> DataConfig {
    let mut cfg = DataConfig::preset(name).unwrap();
    match &mut cfg.source {
        DataSource::Synthetic(s) => (s.train_per_count, s.test_per_count) = (200, 20),
        DataSource::HriStandin(h) => (h.train_trajectories, h.test_trajectories) = (2_000, 200),
        DataSource::TeachingStandin(t) => (t.train_per_count, t.test_per_count) = (500, 50),
        DataSource::Csv(_) => unreachable!("no preset reads a file"),
    }
    cfg
}

fn truths(split: &[Trajectory]) -> impl Iterator<Item = &GroundTruth> {
    split
        .iter()
        .map(|t| t.truth.as_ref().expect("stand-ins carry ground truth"))
}

fn distinct_skills(data: &Dataset) -> BTreeSet<usize> {
    truths(&data.train)
        .flat_map(|g| g.skills.iter().copied())
        .collect()
}

#[test]
fn the_four_data_sets_have_6_12_5_and_12_distinct_skills() {
    for (name, want) in [
        ("synthetic-1d", 6),
        ("synthetic-3d", 12),
        ("hri-2d-standin", 5),
        ("teaching-2d-standin", 12),
    ] {
        let data = generate(&small(name)).unwrap();
        let seen = distinct_skills(&data);
        assert_eq!(seen.len(), want, "{name}: {seen:?}");
        assert_eq!(
            seen.iter().copied().collect::<Vec<_>>(),
            data.task_skills,
            "{name}"
        );
    }
}

#[test]
fn every_ground_truth_is_consistent_with_its_trajectory() {
    for name in ["hri-2d-standin", "teaching-2d-standin"] {
        let data = generate(&small(name)).unwrap();
        assert_eq!(
            (data.dim, data.steps, data.true_skills),
            (2, 200, 12),
            "{name}"
        );
        for gt in truths(&data.train).chain(truths(&data.test)) {
            let n = gt.skills.len();
            assert_eq!(
                (gt.goals.len(), gt.boundaries.len()),
                (n + 1, n - 1),
                "{name}"
            );
            assert!(
                gt.goals.windows(2).all(|w| w[0] != w[1]),
                "{name}: {:?}",
                gt.goals
            );
            let g = data.goal_positions.len();
            let ids: Vec<usize> = gt
                .goals
                .windows(2)
                .map(|w| skill_id(w[0], w[1], g))
                .collect();
            assert_eq!(ids, gt.skills, "{name}");
            assert!(
                gt.boundaries.windows(2).all(|w| w[0] < w[1]),
                "{name}: {:?}",
                gt.boundaries
            );
            assert!(
                gt.boundaries.iter().all(|&b| b > 0 && b < 199),
                "{name}: {:?}",
                gt.boundaries
            );
        }
    }
}

/// The trajectory starts and ends where its ground truth says: at rest near the first
/// and last goal (placement noise 0.1 and tracking noise, 5 sigma; the end also moves
/// with the augmentation, max std 0.1).
#[test]
fn stand_in_trajectories_start_and_end_at_their_goals() {
    for name in ["hri-2d-standin", "teaching-2d-standin"] {
        let data = generate(&small(name)).unwrap();
        for t in &data.train {
            let gt = t.truth.as_ref().unwrap();
            let near = |step: usize, goal: usize, tol: f64| {
                let g = &data.goal_positions[goal];
                let d = ((t.values[step * 2] as f64 - g[0]).powi(2)
                    + (t.values[step * 2 + 1] as f64 - g[1]).powi(2))
                .sqrt();
                assert!(d < tol, "{name}: step {step} is {d} from goal {goal}");
            };
            near(0, gt.goals[0], 0.6);
            near(199, *gt.goals.last().unwrap(), 0.9);
        }
    }
}

#[test]
fn hri_cuts_span_2_to_5_goals_along_the_task_cycle() {
    let cfg = small("hri-2d-standin");
    let DataSource::HriStandin(hri) = &cfg.source else {
        unreachable!()
    };
    let data = generate(&cfg).unwrap();
    let cycle = &hri.task;
    let edges: BTreeSet<(usize, usize)> = (0..cycle.len())
        .map(|i| (cycle[i], cycle[(i + 1) % cycle.len()]))
        .collect();
    let mut counts = BTreeSet::new();
    for gt in truths(&data.train) {
        counts.insert(gt.skills.len());
        for w in gt.goals.windows(2) {
            assert!(
                edges.contains(&(w[0], w[1])),
                "transition {w:?} is not in the task cycle {cycle:?}"
            );
        }
    }
    assert_eq!(
        counts,
        BTreeSet::from([1, 2, 3, 4]),
        "2 to 5 goals are 1 to 4 skills"
    );
    assert_eq!(data.train.len(), 2_000);
    assert_eq!(data.test.len(), 200);
    assert_eq!(
        hri.task_skills(),
        vec![0, 4, 5, 7, 9],
        "0→1, 1→2, 1→3, 2→1, 3→0"
    );
}

#[test]
fn teaching_demonstrations_have_1_3_or_5_skills_by_box_count() {
    let data = generate(&small("teaching-2d-standin")).unwrap();
    for (split, per) in [(&data.train, 500), (&data.test, 50)] {
        assert_eq!(split.len(), 3 * per);
        for (i, gt) in truths(split).enumerate() {
            let boxes = 1 + i / per;
            assert_eq!(gt.skills.len(), 2 * boxes - 1, "trajectory {i}");
        }
    }
    // Every ordered pair of the four places occurs as a transition.
    let pairs: BTreeSet<(usize, usize)> = truths(&data.train)
        .flat_map(|g| g.goals.windows(2).map(|w| (w[0], w[1])).collect::<Vec<_>>())
        .collect();
    assert_eq!(pairs.len(), 12);
}

#[test]
fn stand_ins_are_pure_functions_of_their_config() {
    for name in ["hri-2d-standin", "teaching-2d-standin"] {
        let cfg = small(name);
        let (a, b) = (generate(&cfg).unwrap(), generate(&cfg).unwrap());
        assert_eq!((&a.train, &a.test), (&b.train, &b.test), "{name}");
        let mut other = cfg.clone();
        other.seed = 1;
        assert_ne!(
            a.train[0].values,
            generate(&other).unwrap().train[0].values,
            "{name}"
        );
        // The test set comes from held-out executions or demonstrations.
        assert!(a.test.iter().all(|t| !a.train.contains(t)), "{name}");
    }
}

#[test]
fn the_paper_counts_are_the_presets() {
    let hri = generate(&DataConfig::preset("hri-2d-standin").unwrap()).unwrap();
    assert_eq!((hri.train.len(), hri.test.len()), (30_000, 1_000));
    let cfg = DataConfig::preset("teaching-2d-standin").unwrap();
    let DataSource::TeachingStandin(t) = &cfg.source else {
        unreachable!()
    };
    assert_eq!(
        (t.demonstrations, t.train_per_count, t.boxes.clone()),
        (223, 5_000, vec![1, 2, 3])
    );
}

#[test]
fn run_presets_keep_table_one_and_name_the_stand_ins() {
    let hri = RunConfig::preset("hri-2d-standin").unwrap();
    hri.validate().unwrap();
    assert_eq!(
        (
            hri.model.n_max,
            hri.model.skills,
            hri.train.gamma_d,
            hri.train.mu_d,
            hri.train.p_sigma
        ),
        (4, 6, 10.0, 0.5, 0.15)
    );
    let teach = RunConfig::preset("teaching-2d-standin").unwrap();
    teach.validate().unwrap();
    assert_eq!(
        (
            teach.model.hidden,
            teach.model.n_max,
            teach.model.skills,
            teach.train.lr,
            teach.train.mu_d
        ),
        (32, 5, 12, 5e-4, -0.5)
    );
    for c in [&hri, &teach] {
        assert!(c.data.name.ends_with("-standin"), "{}", c.data.name);
    }
}

fn hri_field(edit: impl Fn(&mut HriConfig)) -> String {
    let mut cfg = DataConfig::preset("hri-2d-standin").unwrap();
    let DataSource::HriStandin(h) = &mut cfg.source else {
        unreachable!()
    };
    edit(h);
    cfg.validate().unwrap_err().field
}

fn teaching_field(edit: impl Fn(&mut TeachingConfig)) -> String {
    let mut cfg = DataConfig::preset("teaching-2d-standin").unwrap();
    let DataSource::TeachingStandin(t) = &mut cfg.source else {
        unreachable!()
    };
    edit(t);
    cfg.validate().unwrap_err().field
}

#[test]
fn bad_stand_in_configs_name_their_field() {
    assert_eq!(hri_field(|h| h.task = vec![0, 1, 0, 0]), "data.source.task");
    assert_eq!(hri_field(|h| h.task = vec![0, 1, 4]), "data.source.task");
    assert_eq!(
        hri_field(|h| h.task = vec![1, 2, 1]),
        "data.source.task",
        "the last goal must move on to the first"
    );
    assert_eq!(
        hri_field(|h| h.goals_per_cut = [1, 5]),
        "data.source.goals_per_cut"
    );
    assert_eq!(hri_field(|h| h.cuts = 0), "data.source.cuts");
    assert_eq!(
        hri_field(|h| h.goals = vec![vec![0.0, 0.0], vec![0.0, 0.0]]),
        "data.source.goals"
    );
    assert_eq!(
        hri_field(|h| h.human.hesitation_probability = 1.5),
        "data.source.human.hesitation_probability"
    );
    assert_eq!(
        hri_field(|h| h.human.dwell = [0.9, 0.3]),
        "data.source.human.dwell"
    );
    assert_eq!(
        hri_field(|h| h.human.tracking_std = f64::NAN),
        "data.source.human.tracking_std"
    );
    assert_eq!(
        hri_field(|h| h.human.duration = 0.01),
        "data.source.human.duration"
    );
    assert_eq!(
        teaching_field(|t| t.boxes = vec![0, 1]),
        "data.source.boxes"
    );
    assert_eq!(
        teaching_field(|t| t.boxes = vec![2, 2]),
        "data.source.boxes"
    );
    assert_eq!(
        teaching_field(|t| t.demonstrations = 2),
        "data.source.demonstrations"
    );
    assert_eq!(
        teaching_field(|t| t.carry_slowdown = 0.0),
        "data.source.carry_slowdown"
    );
    assert_eq!(
        teaching_field(|t| t.augmentation_std = -1.0),
        "data.source.augmentation_std"
    );
}

/// `test_executions: 0` / `test_demonstrations: 0` (issue 19, test split): the
/// test set is cut from the training recordings. Without augmentation noise, a
/// test trajectory then repeats a training one exactly where the same cut or
/// demonstration is drawn, which held-out recordings never do.
#[test]
fn a_zero_held_out_count_takes_the_test_set_from_the_training_recordings() {
    for name in ["hri-2d-standin", "teaching-2d-standin"] {
        let mut cfg = small(name);
        let mut shared = cfg.clone();
        match (&mut cfg.source, &mut shared.source) {
            (DataSource::HriStandin(h), DataSource::HriStandin(s)) => {
                (h.augmentation_std, s.augmentation_std) = (0.0, 0.0);
                s.test_executions = 0;
            }
            (DataSource::TeachingStandin(t), DataSource::TeachingStandin(s)) => {
                (t.augmentation_std, s.augmentation_std) = (0.0, 0.0);
                s.test_demonstrations = 0;
            }
            _ => unreachable!(),
        }
        let held_out = generate(&cfg).unwrap();
        let same = generate(&shared).unwrap();
        assert_eq!(held_out.train, same.train, "{name}: training set unchanged");
        let repeats = |d: &Dataset| d.test.iter().filter(|t| d.train.contains(t)).count();
        assert_eq!(repeats(&held_out), 0, "{name}: held out");
        let n = same.test.len();
        // HRI: 1,000 cuts of ~1,500 possible ones, so most test cuts recur; teaching:
        // every test trajectory is one of the training demonstrations.
        let want = if name == "hri-2d-standin" { n / 3 } else { n };
        assert!(
            repeats(&same) >= want,
            "{name}: {} of {n} test trajectories repeat a training one",
            repeats(&same)
        );
    }
}

/// Issue 19: the stand-ins' ground truth keeps the rest around each boundary,
/// and it is where the hand holds still: inside the rests the hand moves far
/// less per step than outside them. Synthetic data know no rests.
#[test]
fn stand_in_rests_hold_their_boundaries_and_the_hand_is_still_in_them() {
    for name in ["hri-2d-standin", "teaching-2d-standin"] {
        let mut cfg = small(name);
        if let DataSource::HriStandin(h) = &mut cfg.source {
            (h.augmentation_std, h.human.tracking_std) = (0.0, 0.0);
        }
        if let DataSource::TeachingStandin(t) = &mut cfg.source {
            (t.augmentation_std, t.human.tracking_std) = (0.0, 0.0);
        }
        let data = generate(&cfg).unwrap();
        let (mut still, mut moving) = ((0.0, 0usize), (0.0, 0usize));
        for t in data.test.iter().take(100) {
            let gt = t.truth.as_ref().unwrap();
            let rests = gt.rests.as_ref().expect("stand-ins know their rests");
            assert_eq!(rests.len(), gt.boundaries.len(), "{name}");
            for (&[lo, hi], &b) in rests.iter().zip(&gt.boundaries) {
                assert!(
                    lo <= b && b <= hi && hi < data.steps,
                    "{name}: {lo} {b} {hi}"
                );
            }
            assert!(
                rests.windows(2).all(|w| w[0][1] < w[1][0]),
                "{name}: {rests:?}"
            );
            let d = data.dim;
            for s in 1..data.steps {
                let step: f64 = (0..d)
                    .map(|k| (t.values[s * d + k] - t.values[(s - 1) * d + k]) as f64)
                    .map(|v| v * v)
                    .sum::<f64>()
                    .sqrt();
                // Strictly inside a rest (one step of rounding each side).
                let inside = rests.iter().any(|&[lo, hi]| s > lo + 1 && s + 1 < hi);
                let acc = if inside { &mut still } else { &mut moving };
                acc.0 += step;
                acc.1 += 1;
            }
        }
        let (v_still, v_moving) = (still.0 / still.1 as f64, moving.0 / moving.1 as f64);
        assert!(still.1 > 1000, "{name}: {} steps inside rests", still.1);
        assert!(v_still < 0.01 * v_moving, "{name}: {v_still} vs {v_moving}");
    }
    let synthetic = generate(&small("synthetic-1d")).unwrap();
    assert!(synthetic
        .test
        .iter()
        .all(|t| t.truth.as_ref().unwrap().rests.is_none()));
}

/// Issue 19's diagnostics: `hri::test_origins` names, for every HRI test
/// trajectory, the cut it came from, under both test splits: the cut's goals
/// give the trajectory's true skills, and its boundaries are the cut's inner
/// visits. About a quarter of the moves hesitate (`hesitation_probability`).
#[test]
fn hri_test_origins_give_each_test_trajectory_its_cut_and_hesitations() {
    for held_out in [2, 0] {
        let mut cfg = small("hri-2d-standin");
        let DataSource::HriStandin(h) = &mut cfg.source else {
            unreachable!()
        };
        h.test_executions = held_out;
        let hri = h.clone();
        let data = generate(&cfg).unwrap();
        let (runs, origins) = skid::data::hri::test_origins(&cfg, &hri);
        assert_eq!(origins.len(), data.test.len());
        let g = hri.goals.len();
        for (t, c) in data.test.iter().zip(&origins) {
            let gt = t.truth.as_ref().unwrap();
            let goals = &runs[c.run].goals[c.first..c.first + c.goals];
            let skills: Vec<usize> = goals.windows(2).map(|w| skill_id(w[0], w[1], g)).collect();
            assert_eq!(gt.skills, skills, "split {held_out}: cut {c:?}");
            assert_eq!(gt.boundaries.len(), c.goals - 2, "split {held_out}");
        }
        let moves: Vec<bool> = runs.iter().flat_map(|r| r.hesitated.clone()).collect();
        assert!(runs.iter().all(|r| r.hesitated.len() + 1 == r.goals.len()));
        let share = moves.iter().filter(|&&h| h).count() as f64 / moves.len() as f64;
        assert!(
            (hri.human.hesitation_probability - share).abs() < 0.1,
            "{share} of {} moves hesitate",
            moves.len()
        );
    }
}
