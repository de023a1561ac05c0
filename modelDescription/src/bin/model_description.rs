//! Writes both modelDescription.xml files and the docs' variable table:
//! `cargo run -p model_description -- <out dir>` (default target/modelDescription).

use std::path::PathBuf;

use walker3d::variables::table;

fn main() -> std::io::Result<()> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "target/modelDescription".into()),
    );
    std::fs::create_dir_all(out.join("fmi2"))?;
    std::fs::create_dir_all(out.join("fmi3"))?;
    let t = table();
    std::fs::write(
        out.join("fmi2/modelDescription.xml"),
        model_description::fmi2::xml(t),
    )?;
    std::fs::write(
        out.join("fmi3/modelDescription.xml"),
        model_description::fmi3::xml(t),
    )?;
    std::fs::write(out.join("variables.md"), model_description::markdown(t))?;
    println!("wrote {}", out.display());
    Ok(())
}
