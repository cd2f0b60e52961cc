//! OpenFOAM: case writer, runner and result reader.
