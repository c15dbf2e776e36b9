//! `skid bench`: training speed per data-set config, one thread.
use anyhow::Result;

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Timed iterations per config (after 10 warm-up iterations); the median is reported.
    #[arg(long, default_value_t = 100)]
    iterations: usize,
    /// Only this config (synthetic-1d, synthetic-3d, hri-2d-sized, teaching-2d-sized).
    #[arg(long)]
    config: Option<String>,
    /// Print a JSON list of {config, ms_per_iter, flops_per_iter, ...} instead of the table.
    #[arg(long)]
    json: bool,
    /// Instead of timing: print, per config, the SHA-256 of all parameters after this
    /// many training steps (equal digests = bit-identical training across builds).
    #[arg(long, value_name = "STEPS")]
    digest: Option<usize>,
}

pub fn run(args: BenchArgs) -> Result<()> {
    anyhow::ensure!(args.iterations > 0, "--iterations must be at least 1");
    if let Some(steps) = args.digest {
        for (name, cfg) in crate::bench::digest_configs()? {
            if args.config.as_deref().is_none_or(|o| o == name) {
                println!("{name:<20} {}", crate::bench::param_digest(&cfg, steps)?);
            }
        }
        return Ok(());
    }
    let rows = crate::bench::run(args.iterations, args.config.as_deref())?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        print!("{}", crate::bench::table(&rows));
    }
    Ok(())
}
