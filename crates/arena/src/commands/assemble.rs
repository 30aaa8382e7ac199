//! `windarena assemble --out DIR SOURCE…`: the headline table over seeds from comparisons run
//! anywhere, one seed each, from the small `comparison/headline.json` each wrote
//! (`report::assemble`); `--merge FILE…` joins the rows of comparisons of the same seeds run
//! separately to their seeds.

use crate::cli::AssembleArgs;
use anyhow::Result;

/// Run the command.
pub fn run(args: &AssembleArgs) -> Result<()> {
    let path = report::assemble::assemble(&args.sources, &args.merge, &args.out)?;
    eprintln!("{}", path.display());
    Ok(())
}
