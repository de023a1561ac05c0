//! Where the measured data are: the project ships them in its `data/` folder
//! (`data/README.md`: sources, licences, citations), and a user may point elsewhere.
//!
//! The folder is, in this order: the one given (a tool's `--data`), the environment
//! variable [`DATA_ENV`], or the first `data/` holding [`SCHREIBER_DIR`] found in the
//! current folder or one of its parents, then beside the running program or one of
//! its parents (a clone's `target/release/walker3d` finds the clone's). No path of
//! the machine that built the code is fixed in it.

use std::path::{Path, PathBuf};

use super::MeasuredError;

/// The environment variable that names the measured-data folder.
pub const DATA_ENV: &str = "WALKER3D_DATA";
/// The Schreiber & Moissenet (2019) trials, in the data folder.
pub const SCHREIBER_DIR: &str = "schreiber2019";
/// BMClab's walk, in the data folder.
pub const WALK1_FILE: &str = "walk1.forces";
/// The measured-data folder: `given`, else [`DATA_ENV`], else the project's `data/`
/// found from the current folder or the program's (module docs). The error says how
/// to point at one.
pub fn data_dir(given: Option<&Path>) -> Result<PathBuf, MeasuredError> {
    if let Some(dir) = given {
        return existing(dir, "--data");
    }
    if let Some(dir) = std::env::var_os(DATA_ENV).filter(|d| !d.is_empty()) {
        return existing(Path::new(&dir), DATA_ENV);
    }
    let starts = [
        std::env::current_dir().ok(),
        std::env::current_exe()
            .ok()
            .and_then(|exe| exe.parent().map(Path::to_path_buf)),
    ];
    starts
        .iter()
        .flatten()
        .find_map(|start| {
            start
                .ancestors()
                .map(|a| a.join("data"))
                .find(|d| d.join(SCHREIBER_DIR).is_dir())
        })
        .ok_or_else(|| {
            MeasuredError::Walk(format!(
                "no measured data found: no data/ folder holding {SCHREIBER_DIR}/ in the current \
                 folder, the program's, or their parents. Run from inside the project, or point \
                 at the folder with --data DIR or the environment variable {DATA_ENV}=DIR"
            ))
        })
}

fn existing(dir: &Path, by: &str) -> Result<PathBuf, MeasuredError> {
    if dir.is_dir() {
        Ok(dir.to_path_buf())
    } else {
        Err(MeasuredError::Walk(format!(
            "the measured-data folder {} (from {by}) does not exist: give a folder that holds \
             {SCHREIBER_DIR}/ and {WALK1_FILE}, or a folder of trials in the dataset's format",
            dir.display()
        )))
    }
}

/// The folder of Schreiber & Moissenet trials in `data`: `data` itself when it holds the
/// dataset's `anthropometrics.csv` (a folder of trials given directly), else
/// `data/schreiber2019`.
pub fn schreiber_dir(data: &Path) -> PathBuf {
    if data.join("anthropometrics.csv").is_file() {
        data.to_path_buf()
    } else {
        data.join(SCHREIBER_DIR)
    }
}

/// BMClab's `walk1.forces` in `data`.
pub fn walk1_file(data: &Path) -> PathBuf {
    data.join(WALK1_FILE)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The data shipped beside this crate's source.
    fn project_data() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("data")
    }

    #[test]
    fn the_project_s_data_are_found_from_inside_the_project() {
        // Tests run in the crate's folder: the search finds the shipped data there.
        let found = data_dir(None).unwrap();
        assert!(schreiber_dir(&found).join("anthropometrics.csv").is_file());
        assert!(walk1_file(&found).is_file());
        assert_eq!(
            found.canonicalize().unwrap(),
            project_data().canonicalize().unwrap()
        );
    }

    #[test]
    fn a_given_folder_is_taken_and_a_missing_one_refused_with_how_to_fix_it() {
        let data = project_data();
        assert_eq!(data_dir(Some(&data)).unwrap(), data);
        // A folder of trials itself is the dataset; the data root holds it.
        let trials = data.join(SCHREIBER_DIR);
        assert_eq!(schreiber_dir(&trials), trials);
        assert_eq!(schreiber_dir(&data), trials);
        let missing = data.join("no such folder");
        let message = data_dir(Some(&missing)).unwrap_err().to_string();
        assert!(
            message.contains("no such folder") && message.contains("--data"),
            "{message}"
        );
    }
}
