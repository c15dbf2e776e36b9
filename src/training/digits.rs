//! Four significant digits for the drawn tables of a run (`segments.csv.gz`,
//! `library.csv.gz`), so `results/` stays well under its size limit
//! (docs/harness.md, "Compressed segments").
//!
//! Those tables exist for the figures only (no score is computed from them):
//! four digits are 0.05 % of a value at most (a figure moves by a pixel of
//! anti-aliasing at most), and they compress to about two thirds of the full
//! `f32` digits. [`round_columns`]
//! rewrites a table written with full digits into exactly what the writer
//! now writes, because a full-digit `f32` cell parses back to the same bits.

use anyhow::{bail, Context, Result};

/// `x` rounded to four significant digits, as the nearest `f32`, whose
/// shortest `Display` is then those digits. Rust's `{:.3e}` rounds the exact
/// binary value half to even, so the result is a pure function of the bits.
pub fn four_digits(x: f32) -> f32 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    format!("{x:.3e}")
        .parse()
        .expect("a formatted finite f32 parses")
}

/// `csv` (a header line, then rows) with every cell of the named columns
/// parsed as `f32`, rounded by [`four_digits`] and written back with `Display`.
/// Empty cells stay empty; other columns are kept byte for byte.
pub fn round_columns(csv: &str, columns: &[&str]) -> Result<String> {
    let mut lines = csv.lines();
    let header = lines.next().context("the table has no header")?;
    let names: Vec<&str> = header.split(',').collect();
    let mut chosen = Vec::new();
    for c in columns {
        match names.iter().position(|n| n == c) {
            Some(i) => chosen.push(i),
            None => bail!("the table has no column `{c}` (columns: {header})"),
        }
    }
    let mut out = String::with_capacity(csv.len());
    out.push_str(header);
    out.push('\n');
    for (row, line) in lines.enumerate() {
        let mut cells: Vec<String> = line.split(',').map(str::to_string).collect();
        for &i in &chosen {
            let cell = cells
                .get_mut(i)
                .with_context(|| format!("row {} has no cell {}", row + 1, i + 1))?;
            if cell.is_empty() {
                continue;
            }
            let x: f32 = cell
                .parse()
                .with_context(|| format!("row {}: `{cell}` is not a number", row + 1))?;
            *cell = four_digits(x).to_string();
        }
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_digits_known_answers() {
        for (x, shown) in [
            (0.005_778_87_f32, "0.005779"),
            (-0.009_221_937, "-0.009222"),
            (123.456_78, "123.5"),
            (1.0, "1"),
            (-2.5e-7, "-0.00000025"),
            (99_995.0, "100000"),
            (0.0, "0"),
        ] {
            assert_eq!(four_digits(x).to_string(), shown, "{x}");
        }
        assert!(four_digits(f32::NAN).is_nan());
        assert_eq!(four_digits(f32::NEG_INFINITY), f32::NEG_INFINITY);
    }

    #[test]
    fn rounding_twice_changes_nothing() {
        let mut x = 1.234_567e-3_f32;
        for _ in 0..200 {
            let once = four_digits(x);
            assert_eq!(four_digits(once).to_bits(), once.to_bits(), "{x}");
            x *= -1.37;
        }
    }

    #[test]
    fn round_columns_rewrites_only_the_named_columns() {
        let full =
            "trajectory,value,skill,reconstruction\n0,0.00577887,5,-0.009221937\n1,12.345678,,\n";
        let got = round_columns(full, &["value", "reconstruction"]).unwrap();
        assert_eq!(
            got,
            "trajectory,value,skill,reconstruction\n0,0.005779,5,-0.009222\n1,12.35,,\n"
        );
        // What the writer writes now is a fixed point of the rewrite.
        assert_eq!(
            round_columns(&got, &["value", "reconstruction"]).unwrap(),
            got
        );
    }

    #[test]
    fn round_columns_names_a_missing_column_and_a_bad_cell() {
        let e = round_columns("a,b\n1,2\n", &["value"]).unwrap_err();
        assert!(format!("{e:#}").contains("no column `value`"), "{e:#}");
        let e = round_columns("value\nx\n", &["value"]).unwrap_err();
        assert!(format!("{e:#}").contains("row 1: `x`"), "{e:#}");
    }
}
