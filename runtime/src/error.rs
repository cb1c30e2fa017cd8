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
    Merge(crate::render::merge::MergeError),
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
