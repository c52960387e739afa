//! Pitch, intensity and running statistics (under construction).
