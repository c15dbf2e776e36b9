//! JSON values into typed Polars columns.

use polars::prelude::*;
use serde_json::Value as J;

/// Scalars of `summary.json` as (dotted key, value); `config` and `provenance`
/// are skipped (they live in `job.yaml`), lists become JSON text.
pub fn flatten(prefix: &str, v: &J, out: &mut Vec<(String, J)>) {
    match v {
        J::Object(obj) => {
            for (k, child) in obj {
                if prefix.is_empty() && (k == "config" || k == "provenance") {
                    continue;
                }
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, child, out);
            }
        }
        J::Array(_) => out.push((prefix.to_string(), J::String(v.to_string()))),
        _ => out.push((prefix.to_string(), v.clone())),
    }
}

/// A column of one JSON value per row (None = missing): unsigned or signed
/// integers, floats, booleans or strings if every value is one; JSON text otherwise.
pub fn json_column(name: &str, values: &[Option<J>]) -> PolarsResult<Column> {
    let present = || values.iter().flatten();
    let name: PlSmallStr = name.into();
    let col = if present().all(|v| v.is_u64()) && present().next().is_some() {
        Column::new(
            name,
            values
                .iter()
                .map(|v| v.as_ref().and_then(J::as_u64))
                .collect::<Vec<_>>(),
        )
    } else if present().all(|v| v.is_i64() || v.is_u64()) && present().next().is_some() {
        Column::new(
            name,
            values
                .iter()
                .map(|v| v.as_ref().and_then(J::as_i64))
                .collect::<Vec<_>>(),
        )
    } else if present().all(J::is_number) {
        Column::new(
            name,
            values
                .iter()
                .map(|v| v.as_ref().and_then(J::as_f64))
                .collect::<Vec<_>>(),
        )
    } else if present().all(J::is_boolean) {
        Column::new(
            name,
            values
                .iter()
                .map(|v| v.as_ref().and_then(J::as_bool))
                .collect::<Vec<_>>(),
        )
    } else {
        let text = |v: &J| v.as_str().map_or_else(|| v.to_string(), str::to_string);
        Column::new(
            name,
            values
                .iter()
                .map(|v| v.as_ref().map(text))
                .collect::<Vec<_>>(),
        )
    };
    Ok(col)
}
