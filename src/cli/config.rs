//! `teevtol config` (being built; the owning stage replaces this file).

#[derive(clap::Args, Debug)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`teevtol config` is not available in this build")
}
