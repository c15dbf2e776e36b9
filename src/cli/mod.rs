//! Command-line interface: parses arguments and calls the library.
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
    /// Train one model and write curve.csv, summary.json, params, segments.csv, library.csv.
    Train(train::TrainArgs),
    /// Time training iterations on one thread for each data-set config and print a table.
    Bench(bench::BenchArgs),
    #[command(flatten)]
    Harness(harness::HarnessCommand),
    /// Draw a paper figure (fig3 … fig8, or all) from collected results into figures/.
    Figure(figure::FigureArgs),
}

pub fn run() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Train(args) => train::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Harness(cmd) => harness::run(cmd),
        Command::Figure(args) => figure::run(args),
    }
}
