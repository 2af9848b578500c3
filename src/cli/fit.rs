//! `quadlab fit` (CONTRACT §5).

use quadlab_core::{Error, Result};

pub fn run(_args: &[String]) -> Result<()> {
    Err(Error::msg("fit: not built yet"))
}
