//! Errors a user can cause: each renders as one clear line that names the culprit.

pub use nlcsg_lang::ir::{user_node, GraphError};
use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// The graph's structure is wrong (a dangling child, a cycle that cannot terminate, …), or
    /// a parameter's name or value is (see [`GraphError`]).
    Graph(GraphError),
    /// A node's arguments are impossible for some reachable parameter state.
    InvalidNode { node: String, message: String },
    /// The recursion through the graph does not terminate for these parameter values, or goes
    /// deeper than the limit.
    NonTerminating { node: String, message: String },
    /// A path from the root passes more nodes than a path may have
    /// ([`DEPTH_LIMIT`](crate::graph::depth::DEPTH_LIMIT)): rays recurse once per node.
    TooDeep { node: String, limit: u32 },
    /// A model name that is not built in.
    UnknownModel { name: String, valid: Vec<String> },
    /// A render setting that cannot be used: which one (`width`, `height`, `spp`, `bounces`,
    /// `threads`, `lod`, `camera`), and why.
    Setting {
        setting: &'static str,
        message: String,
    },
    /// A picture or chart could not be encoded (`format`: PNG, EXR, chart), or its bytes not
    /// written to the stream it goes to.
    Encode {
        format: &'static str,
        message: String,
    },
    /// The expanded scene (`graph::expand`, for the benchmarks against expansion) would have
    /// more than `max_nodes` nodes.
    ExpansionTooLarge { max_nodes: usize },
    /// The machine could not do what was asked (a thread could not start), or a worker
    /// panicked: not the user's mistake.
    Internal(String),
    /// A file that cannot be read or written.
    Io { path: String, message: String },
    /// The render was cancelled (its [`crate::render::Cancel`] was set) before it finished.
    Cancelled,
    /// A file given as a shard that is not one nlcsg can merge (truncated, foreign, of
    /// another version), or whose pixels do not agree with its header.
    BadShard { path: String, message: String },
    /// Shards that cannot make one picture: of different renders, missing, or twice there.
    Merge(MergeError),
    /// A model file with mistakes: `report` shows each at `path:line:col` with its line.
    ModelFile {
        path: String,
        count: usize,
        report: String,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Graph(e) => e.fmt(f),
            Error::InvalidNode { node, message } => {
                write!(f, "node `{}`: {message}", user_node(node))
            }
            Error::NonTerminating { node, message } => {
                write!(f, "recursion at node `{}`: {message}", user_node(node))
            }
            Error::TooDeep { node, limit } => write!(
                f,
                "node `{}`: a path from the root to it passes more than {limit} nodes, the \
                 most a path may have (a ray recurses once per node on its path): shorten the \
                 chain, or write it as a `repeat`",
                user_node(node)
            ),
            Error::UnknownModel { name, valid } => write!(
                f,
                "unknown model `{name}`; the built-in models are: {}",
                valid.join(", ")
            ),
            Error::Encode { format, message } => write!(f, "cannot write the {format}: {message}"),
            Error::ExpansionTooLarge { max_nodes } => {
                write!(f, "the expansion has more than {max_nodes} nodes")
            }
            Error::Merge(e) => e.fmt(f),
            Error::Setting { message, .. } => f.write_str(message),
            Error::BadShard { path, message } => {
                write!(f, "{path}: not a shard that can be merged: {message}")
            }
            Error::Internal(m) => write!(f, "internal error: {m}"),
            Error::Io { path, message } => write!(f, "{path}: {message}"),
            Error::Cancelled => f.write_str("the render was cancelled before it finished"),
            Error::ModelFile {
                path,
                count,
                report,
            } => write!(
                f,
                "{report}{path}: {count} mistake{} in the model",
                if *count == 1 { "" } else { "s" }
            ),
        }
    }
}

impl Error {
    /// A render setting that cannot be used ([`Error::Setting`]).
    pub fn setting(setting: &'static str, message: impl Into<String>) -> Error {
        Error::Setting {
            setting,
            message: message.into(),
        }
    }

    /// The node the error is about, if it names one.
    pub fn node(&self) -> Option<&str> {
        match self {
            Error::InvalidNode { node, .. }
            | Error::NonTerminating { node, .. }
            | Error::TooDeep { node, .. }
            | Error::Graph(GraphError::InvalidGraph {
                node: Some(node), ..
            }) => Some(node),
            _ => None,
        }
    }
}

impl std::error::Error for Error {}

/// Why shards cannot be merged into one picture.
#[derive(Clone, Debug, PartialEq)]
pub enum MergeError {
    NoShards,
    /// A folder given holds no shard files.
    EmptyFolder {
        folder: String,
    },
    /// The picture would be written over one of the shards it is merged from.
    OverAShard {
        shard: String,
    },
    /// Two shards of different renders.
    DifferentRenders {
        first: String,
        other: String,
        difference: Difference,
    },
    /// A shard given twice (as two files).
    Twice {
        shard: String,
        first: String,
        other: String,
    },
    /// Shards of the render not given: their indices, and the commands that render the
    /// first [`MergeError::COMMANDS_SHOWN`] of them.
    Missing {
        count: u32,
        missing: Vec<u32>,
        commands: Vec<String>,
    },
}

/// How a shard differs from the first one given.
#[derive(Clone, Debug, PartialEq)]
pub enum Difference {
    /// The first line where their settings differ, both ways.
    Settings(String),
    Size {
        this: (u32, u32),
        first: (u32, u32),
    },
    /// Of a render cut into another number of shards.
    Count {
        this: u32,
        first: u32,
    },
    /// Another channel or encoding.
    Channel,
}

impl MergeError {
    /// How many of the missing shards' commands a message shows.
    pub const COMMANDS_SHOWN: usize = 8;
}

impl std::fmt::Display for MergeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MergeError::NoShards => f.write_str("no shards to merge"),
            MergeError::EmptyFolder { folder } => write!(
                f,
                "{folder}: the folder holds no shard files (*.shard-*-of-*.exr)"
            ),
            MergeError::OverAShard { shard } => write!(
                f,
                "{shard}: the picture would be written over this shard, one of those it is \
                 merged from: write it elsewhere with -o"
            ),
            MergeError::DifferentRenders {
                first,
                other,
                difference,
            } => {
                write!(f, "{first} and {other} are shards of different renders: ")?;
                match difference {
                    Difference::Settings(d) => write!(f, "its settings differ: {d}"),
                    Difference::Size { this, first } => write!(
                        f,
                        "its picture is {}×{}, not {}×{}",
                        this.0, this.1, first.0, first.1
                    ),
                    Difference::Count { this, first } => {
                        write!(f, "it is a shard of {this}, not of {first}")
                    }
                    Difference::Channel => f.write_str("its channel differs"),
                }
            }
            MergeError::Twice {
                shard,
                first,
                other,
            } => write!(f, "shard {shard} is there twice: {first} and {other}"),
            MergeError::Missing {
                count,
                missing,
                commands,
            } => {
                let one = missing.len() == 1;
                let list: Vec<String> = missing.iter().map(u32::to_string).collect();
                write!(
                    f,
                    "{} of {count} shards {} missing: {}. Render {} with:",
                    missing.len(),
                    if one { "is" } else { "are" },
                    list.join(", "),
                    if one { "it" } else { "them" },
                )?;
                for c in commands {
                    write!(f, "\n  {c}")?;
                }
                if missing.len() > commands.len() {
                    write!(f, "\n  … and {} more", missing.len() - commands.len())?;
                }
                Ok(())
            }
        }
    }
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    #[test]
    fn messages_name_the_node_the_user_wrote() {
        use super::user_node;
        assert_eq!(user_node("fan.2"), "fan");
        assert_eq!(user_node("row"), "row");
        assert_eq!(user_node("Palm::frond.3"), "Palm::frond");
        assert_eq!(user_node("Palm::frond"), "Palm::frond");
    }
}

impl From<GraphError> for Error {
    fn from(e: GraphError) -> Error {
        Error::Graph(e)
    }
}
