//! `skid figure figN|all`: glue between the command line and `crate::figures`.

use std::path::PathBuf;
use std::str::FromStr;

use anyhow::bail;

use crate::figures::{self, mocap6, Figure, FigureError, Sources, DATA_SETS, STUDIES};

#[derive(clap::Args, Debug)]
pub struct FigureArgs {
    /// fig3 … fig8, or `all` for every figure whose results exist.
    pub figure: String,
    /// The results folder (as `skid run` and `skid collect` write it).
    #[arg(long, value_name = "DIR", default_value = "results")]
    pub results: PathBuf,
    /// Where figN.png and figN.svg go.
    #[arg(long, value_name = "DIR", default_value = "figures")]
    pub out: PathBuf,
    /// Read another spec's results for a data set or study, e.g. `--spec synthetic-1d=smoke`; repeatable.
    #[arg(long = "spec", value_name = "SLOT=SPEC")]
    pub specs: Vec<SlotSpec>,
}

/// `SLOT=SPEC`: a figure slot (a default spec name) and the spec to read for it.
#[derive(Clone, Debug)]
pub struct SlotSpec {
    pub slot: String,
    pub spec: String,
}

impl FromStr for SlotSpec {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let slots: Vec<&str> = DATA_SETS
            .iter()
            .chain(&STUDIES)
            .chain(&mocap6::SLOTS)
            .map(|s| s.spec)
            .collect();
        let (slot, spec) = s.split_once('=').ok_or_else(|| {
            format!(
                "expected SLOT=SPEC, e.g. synthetic-1d=smoke; slots: {}",
                slots.join(", ")
            )
        })?;
        if !slots.contains(&slot) {
            return Err(format!(
                "unknown slot `{slot}`: use one of {}",
                slots.join(", ")
            ));
        }
        if spec.is_empty() {
            return Err(format!(
                "no spec after `{slot}=`: name a results folder, e.g. {slot}=smoke"
            ));
        }
        Ok(Self {
            slot: slot.into(),
            spec: spec.into(),
        })
    }
}

pub fn run(a: FigureArgs) -> anyhow::Result<()> {
    let mut sources = Sources::new(&a.results);
    sources
        .overrides
        .extend(a.specs.iter().map(|s| (s.slot.clone(), s.spec.clone())));
    if a.figure == "all" {
        return draw_all(&sources, &a);
    }
    let figure = Figure::from_str(&a.figure)?;
    report(figures::draw(figure, &sources, &a.out)?);
    Ok(())
}

fn report(d: figures::Drawn) {
    let (w, h) = d.figure.size();
    println!(
        "{}: wrote {} and {} ({w}×{h})",
        d.figure,
        d.png.display(),
        d.svg.display()
    );
    for m in &d.missing {
        println!("  {}: {m}", d.figure);
    }
}

/// Every figure; missing results are skipped with the reason, real failures fail the command.
fn draw_all(sources: &Sources, a: &FigureArgs) -> anyhow::Result<()> {
    let (mut drawn, mut failed) = (0, Vec::new());
    for figure in Figure::ALL {
        match figures::draw(figure, sources, &a.out) {
            Ok(d) => {
                drawn += 1;
                report(d);
            }
            Err(e) if e.is_skip() => println!("{figure}: skipped: {}", skip_reason(&e)),
            Err(e) => {
                eprintln!("{figure}: failed: {e}");
                failed.push(figure.name());
            }
        }
    }
    println!(
        "{drawn} of {} figures drawn into {}",
        Figure::ALL.len(),
        a.out.display()
    );
    if !failed.is_empty() {
        bail!("{} failed: {}", failed.join(", "), "see the messages above");
    }
    Ok(())
}

/// The error text without the leading "figN: " the line already shows.
fn skip_reason(e: &FigureError) -> String {
    let s = e.to_string();
    s.split_once(": ")
        .map_or(s.clone(), |(_, rest)| rest.to_string())
}
