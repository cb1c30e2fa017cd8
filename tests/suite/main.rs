//! The integration tests, one binary: each module is a file named for what it tests, and the
//! whole stack is linked once (not once per file), and its tests share the cores.
//! `cargo test --test suite MODULE::` runs one file's tests.

mod common;

mod allocation;

mod browser;
mod chains;
mod cli;
mod compile_fail;
mod compiled;
mod csg;
mod failures;
mod frames;
mod graph;
mod hygiene;
mod kubernetes;
mod language;
mod lod;
mod long_expressions;
mod model_files;
mod natural;
mod nonlinear;
mod nonlinear_reference;
mod primitives;
mod render;
mod serve;
mod shards;
mod slurm;
