//! `viewplan sensor list|show`: the built-in sensors, each value's source, and a sensor file to
//! start a custom one from.

use anyhow::{bail, Result};
use clap::Subcommand;
use viewplan::sensor::{preset, preset_names, PRESETS};

#[derive(Subcommand)]
pub enum SensorCommand {
    /// Lists the built-in sensors (`--sensor NAME`).
    List,
    /// Prints a built-in sensor's values, or with --toml a sensor file of them.
    Show {
        name: String,
        /// Print it as a sensor file (TOML), to edit and pass as `--sensor FILE`.
        #[arg(long)]
        toml: bool,
    },
}

pub fn run(cmd: &SensorCommand) -> Result<()> {
    match cmd {
        SensorCommand::List => {
            for p in PRESETS {
                println!("{:<20} {}", p.name, p.description);
                println!("{:<20} source: {}", "", p.source);
            }
        }
        SensorCommand::Show { name, toml } => {
            let Some(p) = preset(name) else {
                bail!("no built-in sensor `{name}`: the presets are {}", preset_names());
            };
            if *toml {
                print!("{}", p.to_toml());
                return Ok(());
            }
            let [w, h] = p.camera_resolution;
            let [fx, fy] = p.camera_fov_deg;
            println!("{} — {}", p.name, p.description);
            println!("camera        {w} × {h} px, field of view {fx}° × {fy}°");
            match &p.projector {
                Some(q) => {
                    let [w, h] = q.resolution;
                    let [fx, fy] = q.fov_deg;
                    println!(
                        "projector     {w} × {h}, field of view {fx}° × {fy}°, {} mm along camera x, turned {}° about camera y",
                        q.baseline * 1e3,
                        q.tilt_deg
                    );
                }
                None => println!("projector     none"),
            }
            let [near, far] = p.depth_of_field;
            println!("depth of field {} – {} mm", near * 1e3, far * 1e3);
            println!("max incidence {}°", p.max_incidence_deg);
            println!("source        {}", p.source);
        }
    }
    Ok(())
}
