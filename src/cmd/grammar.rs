//! `btc grammar`: the grammar as grammatical evolution sees it.
//!
//! GE has no grammar file of its own: `bt-ge` compiles the `cedrata` rule of `bt.pest`
//! into a BNF table. This prints that BNF (`<rule> ::= choice | choice`, the start rule
//! and every rule it reaches), or, with `--pest`, the pest file itself.

/// Arguments of `btc grammar`.
#[derive(clap::Args)]
pub struct Args {
    /// Print the raw pest grammar (`grammar/src/bt.pest`) instead of the BNF.
    #[arg(long)]
    pest: bool,
    /// Start rule of the BNF (default: `cedrata`, the strict rule GE derives from).
    #[arg(
        long,
        value_name = "RULE",
        default_value = "cedrata",
        conflicts_with = "pest"
    )]
    start: String,
}

pub fn run(args: Args) -> u8 {
    let text = if args.pest {
        bt_grammar::GRAMMAR.to_string()
    } else {
        let grammar = if args.start == "cedrata" {
            bt_ge::Grammar::cedrata()
        } else {
            bt_ge::Grammar::compile(bt_grammar::GRAMMAR, &args.start, &[])
        };
        match grammar {
            Ok(g) => g.bnf(),
            Err(e) => {
                eprintln!("error: cannot derive a BNF from rule `{}`: {e}", args.start);
                return super::USAGE;
            }
        }
    };
    super::output::print(&text).err().unwrap_or(super::OK)
}
