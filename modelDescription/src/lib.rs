//! modelDescription.xml generation lands with the FMU issue (#3).
