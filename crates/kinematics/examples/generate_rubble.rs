//! Writes the committed rubble fixtures `fixtures/scenes/rubble.stl` and `rubble.xyz` (mm) from
//! `modex_kinematics::scene_data::rubble::fixture_files`; a test checks that the committed
//! files are exactly what this writes, so edit the generator, never the files.
//!
//! `cargo run -p modex-kinematics --example generate_rubble [output folder]`

use modex_kinematics::scene_data::rubble::fixture_files;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let folder = std::env::args_os().nth(1).map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenes"),
        PathBuf::from,
    );
    std::fs::create_dir_all(&folder)?;
    for (name, bytes) in fixture_files()? {
        let path = folder.join(name);
        std::fs::write(&path, &bytes)?;
        println!("wrote {} ({} bytes)", path.display(), bytes.len());
    }
    Ok(())
}
