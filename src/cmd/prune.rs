//! `btc prune` (not implemented yet).

/// Arguments of `btc prune`.
#[derive(clap::Args)]
pub struct Args {
    /// Remaining arguments.
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    rest: Vec<String>,
}

pub fn run(args: Args) -> u8 {
    let _ = args.rest;
    eprintln!("error: `btc prune` is not implemented yet");
    super::USAGE
}
