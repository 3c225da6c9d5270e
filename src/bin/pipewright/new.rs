//! `pipewright new NAME`.

use std::path::PathBuf;

use pipewright::Error;

/// `pipewright new`.
#[derive(clap::Args)]
pub struct NewArgs {
    /// The directory to create (refused if it exists).
    pub name: PathBuf,
}

impl NewArgs {
    /// Writes the project.
    pub fn run(self) -> Result<(), Error> {
        let name = self.name;
        pipewright::scaffold::new_project(&name)
            .map(|pipeline| outln!("wrote {}; run it with `pipewright run {}`", name.display(), pipeline.display()))
    }
}
