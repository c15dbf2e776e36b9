//! Command-line interface: parses arguments and calls the library.
mod apply;
mod bench;
mod figure;
pub mod harness;
mod slurm;
mod train;

use clap::Parser;

#[derive(Parser, Debug)]
#[command(
    name = "skid",
    version,
    about = "SKID: skill discovery from raw trajectories (Tanneberg et al., RA-L 2021)"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(clap::Subcommand, Debug)]
pub enum Command {
    /// Train one model and write curve.csv, summary.json, params, segments.csv.gz, library.csv.gz.
    Train(train::TrainArgs),
    /// Segment recordings (of any length) with a trained model: segments.csv, labels.csv, metrics.json, segments.png.
    Segment(apply::SegmentArgs),
    /// Chain learned skills into one path for a robot (path.csv, the jumps between skills).
    Compose(apply::ComposeArgs),
    /// Print a trained model's skill library as a table and draw it.
    Library(apply::LibraryArgs),
    /// Time training iterations on one thread for each data-set config and print a table.
    Bench(bench::BenchArgs),
    #[command(flatten)]
    Harness(harness::HarnessCommand),
    /// Draw a paper figure (fig3 … fig8, or all) from collected results into figures/.
    Figure(figure::FigureArgs),
}

pub fn run() -> anyhow::Result<()> {
    let cli = Cli::parse();
    let trains = match &cli.command {
        Command::Train(_) => true,
        Command::Harness(cmd) => cmd.trains(),
        // Bench, figures and applying a trained model do not write results.
        _ => false,
    };
    if let Some(warning) = trains.then(crate::provenance::platform_warning).flatten() {
        eprintln!("{warning}");
    }
    match cli.command {
        Command::Train(args) => train::run(args),
        Command::Segment(args) => apply::segment(args),
        Command::Compose(args) => apply::compose(args),
        Command::Library(args) => apply::library(args),
        Command::Bench(args) => bench::run(args),
        Command::Harness(cmd) => harness::run(cmd),
        Command::Figure(args) => figure::run(args),
    }
}
