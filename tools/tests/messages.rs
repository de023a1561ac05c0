//! What the command line tells a person when their input is wrong: a sentence that
//! names the file or folder and what to do, never Rust's debug form.

use std::process::Command;

fn walker3d(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_walker3d"))
        .args(args)
        .output()
        .expect("the walker3d program runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Rust's debug form of an error, which a message must not show.
fn debug_formatted(message: &str) -> bool {
    ["Os {", "Custom {", "kind:", "Io(", "Format(", "Walk("]
        .iter()
        .any(|d| message.contains(d))
}

#[test]
fn a_missing_data_folder_is_named_with_how_to_point_elsewhere() {
    let (ok, message) = walker3d(&["fit", "--data", "/no/such/folder", "--trial", "2014004_C4_02"]);
    assert!(!ok, "the fit fails");
    assert!(
        message.contains("/no/such/folder") && message.contains("--data"),
        "{message}"
    );
    assert!(!debug_formatted(&message), "{message}");
}

#[test]
fn a_folder_without_the_dataset_s_files_is_a_sentence_naming_the_file() {
    let dir = std::env::temp_dir().join(format!("walker3d-empty-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (ok, message) = walker3d(&["fit", "--data", dir.to_str().unwrap(), "--trial", "2014004_C4_02"]);
    std::fs::remove_dir_all(&dir).ok();
    assert!(!ok, "the fit fails");
    assert!(message.contains("anthropometrics.csv"), "{message}");
    assert!(!debug_formatted(&message), "{message}");
}

#[test]
fn a_table_with_a_bad_value_names_its_row_and_column() {
    let path = std::env::temp_dir().join(format!("walker3d-bad-{}.csv", std::process::id()));
    std::fs::write(
        &path,
        "time,Fx_left,Fy_left,Fz_left,Fx_right,Fy_right,Fz_right\n0,0,0,0,0,0,0\n0.001,0,0,NaN,0,0,0\n",
    )
    .unwrap();
    let (ok, message) = walker3d(&["fit", "--table", path.to_str().unwrap()]);
    std::fs::remove_file(&path).ok();
    assert!(!ok, "the fit fails");
    assert!(
        message.contains("column 4") && message.contains("not finite"),
        "{message}"
    );
    assert!(!debug_formatted(&message), "{message}");
}
