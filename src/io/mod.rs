//! Input and output: scenario files, node sets, VTK, CSV, JSON, PNG.
