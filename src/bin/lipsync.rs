//! The `lipsync` command line (under construction).
fn main() {}
