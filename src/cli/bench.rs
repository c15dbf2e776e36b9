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
    /// Instead of timing: check that this CPU's eight-step (AVX2) spatial-transformer
    /// kernels equal the scalar ones to the bit on N random windows per shape, and
    /// exit non-zero if not (docs/performance.md, change 18).
    #[arg(long, value_name = "N", num_args = 0..=1, default_missing_value = "200")]
    check_kernels: Option<usize>,
}

pub fn run(args: BenchArgs) -> Result<()> {
    anyhow::ensure!(args.iterations > 0, "--iterations must be at least 1");
    if let Some(per_shape) = args.check_kernels {
        return check_kernels(per_shape);
    }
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

fn check_kernels(per_shape: usize) -> Result<()> {
    anyhow::ensure!(
        per_shape > 0,
        "--check-kernels N needs N ≥ 1 windows per shape (default 200)"
    );
    match crate::model::st::check_against_scalar(per_shape) {
        Ok(0) => {
            println!("kernels: no AVX2 on this CPU; the scalar kernels run, nothing to compare")
        }
        Ok(n) => println!("kernels: the eight-step kernels equal the scalar ones on {n} windows"),
        Err(e) => anyhow::bail!(
            "kernels: {e}; this CPU (or emulator) computes an AVX2 kernel differently, \
             so results here would not be bit-identical to other machines"
        ),
    }
    Ok(())
}
