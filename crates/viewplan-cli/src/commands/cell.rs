//! `viewplan cell show|check`: the resolved cell, or a cell file checked with a stand-in part.

use std::path::PathBuf;

use anyhow::Result;
use clap::Subcommand;
use viewplan::cell::{Cell, CellModel};
use viewplan::mesh::MeshOptions;
use viewplan::surface::{MeshInput, Surface};

#[derive(Subcommand)]
pub enum CellCommand {
    /// Prints the resolved cell (the built-in default stage without FILE).
    Show { file: Option<PathBuf> },
    /// Validates a cell file and says what to fix.
    Check { file: PathBuf },
}

pub fn run(cmd: &CellCommand) -> Result<()> {
    match cmd {
        CellCommand::Show { file } => {
            let c = match file {
                Some(p) => Cell::from_toml_file(p)?,
                None => Cell::default_stage(),
            };
            print!("{}", c.describe());
        }
        CellCommand::Check { file } => {
            let c = Cell::from_toml_file(file)?;
            // Build the collision model too (meshes load, hulls build) with a stand-in part.
            let probe = Surface::load(
                &MeshInput::Example("parallelepiped".into()),
                &MeshOptions::default(),
            )?;
            let model = CellModel::new(c, &probe)?;
            if let Some((a, b)) = model.collision(&model.cell.home) {
                println!("warning: at home, `{a}` and `{b}` are closer than the clearance; allow the pair or move home");
            }
            println!(
                "{}: ok ({} joints, tip `{}`)",
                file.display(),
                model.chain().dof(),
                model.chain().robot.links[model.chain().tip].name
            );
        }
    }
    Ok(())
}
