//! `skid summarize`: the median and interquartile range over seeds of chosen
//! `runs.csv` columns, as the markdown rows of the tables in
//! docs/reproduction.md ("0.218 [0.208, 0.241]"), so every number there can be
//! printed again from the stored results by one command.

use anyhow::bail;
use polars::prelude::*;

/// One row per group of `by` (or one row for all runs, named `all`): the group, the runs,
/// then `median [q25, q75]` of each of `columns` over the runs that have a
/// value (linear interpolation, as [`super::bands`]); `-` where none has.
pub fn markdown(
    df: &DataFrame,
    by: Option<&str>,
    all: &str,
    columns: &[&str],
) -> anyhow::Result<String> {
    let groups: Vec<String> = match by {
        Some(b) => strings(df, b)?,
        None => vec![String::new(); df.height()],
    };
    let mut order: Vec<&String> = Vec::new();
    groups.iter().for_each(|g| {
        if !order.contains(&g) {
            order.push(g)
        }
    });
    let values: Vec<Vec<Option<f64>>> = columns
        .iter()
        .map(|c| floats(df, c))
        .collect::<anyhow::Result<_>>()?;
    let mut head = format!("| {} | runs |", by.unwrap_or("runs of"));
    columns.iter().for_each(|c| head += &format!(" {c} |"));
    let mut out = head + "\n|---|---|" + &"---|".repeat(columns.len()) + "\n";
    for g in order {
        let rows: Vec<usize> = (0..groups.len()).filter(|&i| &groups[i] == g).collect();
        let mut line = format!(
            "| {} | {} |",
            if by.is_none() { all } else { g },
            rows.len()
        );
        for col in &values {
            let mut v: Vec<f64> = rows
                .iter()
                .filter_map(|&i| col[i])
                .filter(|x| !x.is_nan())
                .collect();
            line += &format!(" {} |", cell(&mut v));
        }
        out += &line;
        out.push('\n');
    }
    Ok(out)
}

fn cell(v: &mut [f64]) -> String {
    if v.is_empty() {
        return "-".into();
    }
    v.sort_by(f64::total_cmp);
    let [lo, mid, hi] = [0.25, 0.5, 0.75].map(|q| quantile(v, q));
    format!("{} [{}, {}]", num(mid), num(lo), num(hi))
}

/// Linear interpolation between the order statistics (numpy's default).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let k = (sorted.len() - 1) as f64 * q;
    let (i, f) = (k.floor() as usize, k - k.floor());
    let j = (i + 1).min(sorted.len() - 1);
    sorted[i] + (sorted[j] - sorted[i]) * f
}

/// Three decimals for scores, fewer for large numbers (log-likelihoods, counts).
fn num(x: f64) -> String {
    match x.abs() {
        a if a >= 1000.0 => format!("{x:.0}"),
        a if a >= 100.0 => format!("{x:.1}"),
        _ => format!("{x:.3}"),
    }
}

fn column<'a>(df: &'a DataFrame, name: &str) -> anyhow::Result<&'a Column> {
    df.column(name).map_err(|_| {
        let names: Vec<String> = df
            .get_column_names()
            .iter()
            .map(|n| n.to_string())
            .collect();
        anyhow::anyhow!(
            "runs.csv has no column `{name}`; it has {}",
            names.join(", ")
        )
    })
}

fn floats(df: &DataFrame, name: &str) -> anyhow::Result<Vec<Option<f64>>> {
    let c = column(df, name)?;
    let c = c
        .cast(&DataType::Float64)
        .map_err(|e| anyhow::anyhow!("column `{name}` is not numeric: {e}"))?;
    let f = c.f64()?;
    Ok((0..f.len()).map(|i| f.get(i)).collect())
}

fn strings(df: &DataFrame, name: &str) -> anyhow::Result<Vec<String>> {
    let c = column(df, name)?;
    let c = c.cast(&DataType::String)?;
    let s = c.str()?;
    if s.null_count() == s.len() && !s.is_empty() {
        bail!("column `{name}` is empty");
    }
    Ok((0..s.len())
        .map(|i| s.get(i).unwrap_or("").to_string())
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_and_quartiles_per_group_as_markdown_rows() {
        let df = df!(
            "method" => ["a", "b", "a", "a", "b"],
            "x" => [Some(1.0), Some(10.0), Some(2.0), Some(4.0), None::<f64>],
        )
        .unwrap();
        let md = markdown(&df, Some("method"), "", &["x"]).unwrap();
        let lines: Vec<&str> = md.lines().collect();
        assert_eq!(lines[0], "| method | runs | x |");
        // a: 1, 2, 4 -> median 2, q25 1.5, q75 3; b: only 10 has a value.
        assert_eq!(lines[2], "| a | 3 | 2.000 [1.500, 3.000] |");
        assert_eq!(lines[3], "| b | 2 | 10.000 [10.000, 10.000] |");
        let all = markdown(&df, None, "spec", &["x"]).unwrap();
        assert!(all.contains("| spec | 5 | 3.000 [1.750, 5.500] |"), "{all}");
        assert!(markdown(&df, None, "spec", &["y"])
            .unwrap_err()
            .to_string()
            .contains("no column `y`"));
    }
}
