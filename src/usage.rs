//! The command line's errors: its own mistakes (a flag or an argument that cannot be used, a
//! `--shard` that does not fit the cluster) beside what the library reports. The library's
//! [`nlcsg_runtime::Error`] has no such variant: a program that renders through the library
//! never parses flags.

use std::fmt;

#[derive(Debug)]
pub enum CliError {
    /// A command-line argument or flag that cannot be used; the message says why and what to
    /// write instead.
    Usage(String),
    /// What the library reports (a model that cannot be built, a file, a render setting, …).
    Library(nlcsg_runtime::Error),
}

pub type CliResult<T, E = CliError> = std::result::Result<T, E>;

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Usage(m) => f.write_str(m),
            CliError::Library(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for CliError {}

impl From<nlcsg_runtime::Error> for CliError {
    fn from(e: nlcsg_runtime::Error) -> CliError {
        CliError::Library(e)
    }
}

impl From<nlcsg_runtime::error::GraphError> for CliError {
    fn from(e: nlcsg_runtime::error::GraphError) -> CliError {
        CliError::Library(e.into())
    }
}
