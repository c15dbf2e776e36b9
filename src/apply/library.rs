//! The skill library as a table: a researcher's first look at what was learned.
//! Each skill's start and end point (decoded from its one-hot, data units), its
//! share of the test set's time and how often the test model used it, and its
//! most likely successor under the conditioning layer (Sec. II-A).

use std::fmt::Write as _;

use serde::Serialize;

use crate::evaluation::Segmentation;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SkillRow {
    /// Library index, 0-based (shown from 1).
    pub skill: usize,
    pub start: Vec<f64>,
    pub end: Vec<f64>,
    /// Share of the test set's segmented time spent in this skill.
    pub share: f64,
    /// Segments of the test set that use it.
    pub uses: usize,
    pub successor: usize,
    pub successor_probability: f64,
}

/// One row per skill of `library` (each L × `dim`, data units).
pub fn table(
    library: &[Vec<f32>],
    dim: usize,
    conditioning: &[Vec<f64>],
    test: &[Segmentation],
) -> Vec<SkillRow> {
    let mut time = vec![0.0f64; library.len()];
    let mut uses = vec![0usize; library.len()];
    for g in test.iter().flat_map(|s| &s.segments) {
        time[g.2] += (g.1 - g.0) as f64;
        uses[g.2] += 1;
    }
    let total: f64 = time.iter().sum::<f64>().max(f64::MIN_POSITIVE);
    library
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let row = &conditioning[k];
            let successor = (0..row.len()).fold(0, |b, j| if row[j] > row[b] { j } else { b });
            SkillRow {
                skill: k,
                start: s[..dim].iter().map(|&v| v as f64).collect(),
                end: s[s.len() - dim..].iter().map(|&v| v as f64).collect(),
                share: time[k] / total,
                uses: uses[k],
                successor,
                successor_probability: row[successor],
            }
        })
        .collect()
}

fn point(p: &[f64]) -> String {
    let parts: Vec<String> = p.iter().map(|v| format!("{v:.3}")).collect();
    format!("({})", parts.join(", "))
}

/// The table as aligned text, skills from 1.
pub fn text(rows: &[SkillRow]) -> String {
    let cells: Vec<[String; 6]> = rows
        .iter()
        .map(|r| {
            [
                (r.skill + 1).to_string(),
                point(&r.start),
                point(&r.end),
                format!("{:.1} %", 100.0 * r.share),
                r.uses.to_string(),
                format!("{} (p = {:.2})", r.successor + 1, r.successor_probability),
            ]
        })
        .collect();
    let head = ["skill", "start", "end", "time share", "uses", "likely next"];
    let width: Vec<usize> = (0..6)
        .map(|c| {
            cells
                .iter()
                .map(|r| r[c].len())
                .chain([head[c].len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut s = String::new();
    let line = |s: &mut String, row: &[&str]| {
        let padded: Vec<String> = row
            .iter()
            .zip(&width)
            .map(|(c, w)| format!("{c:<w$}"))
            .collect();
        let _ = writeln!(s, "{}", padded.join("  ").trim_end());
    };
    line(&mut s, &head);
    for r in &cells {
        line(&mut s, &r.iter().map(String::as_str).collect::<Vec<_>>());
    }
    s
}

/// The table as CSV, skills from 1, points as one column per dimension.
pub fn csv(rows: &[SkillRow]) -> String {
    let dim = rows.first().map_or(0, |r| r.start.len());
    let cols: Vec<String> = (0..dim)
        .map(|d| format!("start_{d}"))
        .chain((0..dim).map(|d| format!("end_{d}")))
        .collect();
    let mut s = format!(
        "skill,{},time_share,uses,successor,successor_probability\n",
        cols.join(",")
    );
    for r in rows {
        let pts: Vec<String> = r.start.iter().chain(&r.end).map(f64::to_string).collect();
        let _ = writeln!(
            s,
            "{},{},{},{},{},{}",
            r.skill + 1,
            pts.join(","),
            r.share,
            r.uses,
            r.successor + 1,
            r.successor_probability
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shares_uses_and_successors_come_from_the_test_segments_and_the_layer() {
        let lib = vec![vec![0.0, 1.0], vec![1.0, 0.0]];
        let cond = vec![vec![0.2, 0.8], vec![0.7, 0.3]];
        let seg = |s: Vec<(f32, f32, usize)>| Segmentation {
            segments: s,
            canvas: Vec::new(),
        };
        let test = [
            seg(vec![(0.0, 0.5, 0), (0.5, 1.0, 1)]),
            seg(vec![(0.0, 1.0, 0)]),
        ];
        let rows = table(&lib, 1, &cond, &test);
        assert_eq!(rows[0].uses, 2);
        assert!((rows[0].share - 0.75).abs() < 1e-12);
        assert_eq!((rows[0].start[0], rows[0].end[0]), (0.0, 1.0));
        assert_eq!((rows[0].successor, rows[1].successor), (1, 0));
        assert!(text(&rows).contains("2 (p = 0.80)"));
        assert_eq!(csv(&rows).lines().count(), 3);
    }
}
