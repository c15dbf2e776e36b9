//! Median and quantile bands over seeds (Fig. 5: median with 50 % and 90 % bands).

use polars::prelude::*;

/// The quantiles of the 90 % band, the 50 % band and the median.
pub const BAND_QUANTILES: [f64; 5] = [0.05, 0.25, 0.5, 0.75, 0.95];

/// For every group of `by` (e.g. the sweep columns and `iteration`), the
/// `quantiles` of `value` over the group's rows (linear interpolation), in
/// columns named `<value>_q<percent>` (`test_ll_q50`), sorted by `by`.
#[allow(deprecated)] // Eager group-by aggregations are deprecated in favour of `lazy`, which we do not build (docs/harness.md).
pub fn bands(
    df: &DataFrame,
    by: &[&str],
    value: &str,
    quantiles: &[f64],
) -> PolarsResult<DataFrame> {
    let groups = df.group_by_stable(by.iter().copied())?;
    let mut out: Option<DataFrame> = None;
    for &q in quantiles {
        let agg = groups
            .clone()
            .select([value])
            .quantile(q, QuantileMethod::Linear)?;
        let mut col = agg.column(&format!("{value}_quantile_{q:.2}"))?.clone();
        col.rename(format!("{value}_q{:02}", (q * 100.0).round() as u32).into());
        match &mut out {
            None => {
                let mut keys = agg.select(by.iter().copied())?;
                keys.with_column(col)?;
                out = Some(keys);
            }
            Some(o) => {
                o.with_column(col)?;
            }
        }
    }
    let out = out.unwrap_or_else(|| {
        df.select(by.iter().copied())
            .expect("the group columns exist")
            .clear()
    });
    out.sort(
        by.iter().copied(),
        SortMultipleOptions::new().with_maintain_order(true),
    )
}
