//! The FMU packager lands with the FMU issue (#3).
