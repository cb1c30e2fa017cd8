//! Model files (`.nlcsg`) read at run time: the language crate's front end, the runtime's graph,
//! and every mistake reported as `file:line:col` with the line and a caret under the culprit.

use codespan_reporting::diagnostic::{Diagnostic, Label, Severity};
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term;
use nlcsg_lang::front;
use nlcsg_runtime::error::{Error, Result};
use nlcsg_runtime::graph::Graph;
use std::path::Path;

/// A model file, compiled for the interpreter.
pub struct ModelFile {
    pub graph: Graph,
    /// What the file's `scene { … }` block says.
    pub scene: nlcsg_lang::ir::Scene,
    /// Where each node of the graph is written, by name.
    pub places: Places,
    /// The text it was read from.
    pub source: String,
    /// The system's name as written (`Palm`; the graph's is its snake case, `palm`).
    pub system: String,
}

impl ModelFile {
    /// `e`, an error building this file's model, placed at its node (see [`Places::placed`]);
    /// `path` names the file.
    pub fn placed(&self, path: &str, e: Error) -> Error {
        self.places.placed(path, &self.source, e)
    }
}

/// What building `file`'s model finds at each of `value_sets` (values of its parameters, in
/// order): every error, at its node's place (line 0 where it has none), each once.
pub fn build_mistakes(
    file: &ModelFile,
    value_sets: &[Vec<f64>],
    options: nlcsg_runtime::prepared::Options,
) -> Vec<front::Diagnostic> {
    let mut out: Vec<front::Diagnostic> = vec![];
    for values in value_sets {
        if let Err(e) = nlcsg_runtime::Interpreter::with_options(&file.graph, values, options) {
            let mistake = file.places.mistake(&e);
            if !out.contains(&mistake) {
                out.push(mistake);
            }
        }
    }
    out
}

/// Where each node of a model file's graph is written, by its name in the graph: the errors
/// found when a model is built name a node, and are reported there, like syntax errors.
#[derive(Clone, Debug, Default)]
pub struct Places(std::collections::HashMap<String, front::Diagnostic>);

impl Places {
    /// `e` as a mistake at the place of the node it names; at line 0 (no place) when it names
    /// none, or one the file does not hold.
    pub fn mistake(&self, e: &Error) -> front::Diagnostic {
        let message = format!("the model cannot be built: {e}");
        match e.node().and_then(|n| self.0.get(n)) {
            Some(at) => front::Diagnostic {
                message,
                ..at.clone()
            },
            None => front::Diagnostic {
                line: 0,
                column: 0,
                end_column: 0,
                message,
            },
        }
    }

    /// `e`, an error building the model of file `path` holding `source`, as that file's
    /// mistake: reported at its node's line and column with the line and a caret, when it
    /// names a node.
    pub fn placed(&self, path: &str, source: &str, e: Error) -> Error {
        let mistake = self.mistake(&e);
        if mistake.line == 0 {
            return e;
        }
        Error::ModelFile {
            path: path.to_string(),
            count: 1,
            report: report(path, source, &[mistake], Severity::Error),
        }
    }
}

/// The largest model file read.
pub const MAX_FILE_BYTES: u64 = 4 << 20;

/// Whether `name` on the command line means a file rather than a built-in model.
pub fn is_path(name: &str) -> bool {
    name.ends_with(".nlcsg") || name.contains('/') || name.contains(std::path::MAIN_SEPARATOR)
}

/// Reads, checks and compiles the model file at `path`: its system named `system` (by its
/// name or the snake-case name the CLI shows), or without one the file's last system.
pub fn load(path: &Path, system: Option<&str>) -> Result<ModelFile> {
    let io = |message: String| Error::Io {
        path: path.display().to_string(),
        message,
    };
    let size = std::fs::metadata(path)
        .map_err(|e| io(e.to_string()))?
        .len();
    if size > MAX_FILE_BYTES {
        return Err(io(format!(
            "{size} bytes, more than the {MAX_FILE_BYTES} a model file may have (reading one \
             takes about 200 bytes of memory per byte of text: a union of a million spheres, \
             16 MB, took 3.4 GB); give repeated parts a name, or write them as a `repeat`"
        )));
    }
    let source = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let name = path.display().to_string();
    match check(&source, system) {
        Ok((file, warnings)) => {
            if !warnings.is_empty() {
                eprint!("{}", report(&name, &source, &warnings, Severity::Warning));
            }
            Ok(file)
        }
        // A mistake with no place in the text (no system of that name): one line.
        Err(mistakes) if mistakes.iter().all(|m| m.line == 0) => Err(Error::Usage(format!(
            "{name}: {}",
            mistakes
                .iter()
                .map(|m| m.message.as_str())
                .collect::<Vec<_>>()
                .join("; ")
        ))),
        Err(mistakes) => Err(Error::ModelFile {
            path: name.clone(),
            count: mistakes.len(),
            report: report(&name, &source, &mistakes, Severity::Error),
        }),
    }
}

/// The stack the front end reads a model file on. It recurses along what it reads: the
/// language crate refuses text that nests past what it can read on the compiler's stack
/// ([`nlcsg_lang::MAX_PARSE_DEPTH`]), and the compiler's stack is what `pl_system!` has,
/// while a model file may be read on any thread (a server's, say, of 2 MiB). On a stack of its
/// own, this large, anything the language lets through is read with room to spare, whatever the
/// calling thread's. (Only what is used of it is ever backed by memory.)
const FRONT_STACK: usize = 256 << 20;

/// The front end on a model file's text: its system named `system` (or its last) compiled
/// for the interpreter, with the warnings; or every mistake, each at its line and column.
/// Runs on a thread with a stack of its own ([`FRONT_STACK`]).
pub fn check(
    source: &str,
    system: Option<&str>,
) -> std::result::Result<(ModelFile, Vec<front::Diagnostic>), Vec<front::Diagnostic>> {
    std::thread::scope(|scope| {
        let reader = std::thread::Builder::new()
            .name("nlcsg model file".into())
            .stack_size(FRONT_STACK)
            .spawn_scoped(scope, || check_here(source, system));
        match reader {
            Ok(reader) => reader
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic)),
            // No thread to be had: read it here, as deep as this thread's stack allows.
            Err(_) => check_here(source, system),
        }
    })
}

/// [`check`] on the calling thread.
fn check_here(
    source: &str,
    system: Option<&str>,
) -> std::result::Result<(ModelFile, Vec<front::Diagnostic>), Vec<front::Diagnostic>> {
    // Every system lowered and checked; only the one wanted is compiled whole.
    let mut all = front::lower_source(source)?;
    let snake = |name: &String| nlcsg_lang::ir::snake_case(name);
    let index = match system {
        None => all.len().checked_sub(1),
        Some(s) => all.names().iter().position(|n| n == s || snake(n) == s),
    };
    let Some(index) = index else {
        let names: Vec<String> = all.names().iter().map(|n| format!("`{n}`")).collect();
        let message = match system {
            Some(s) if !names.is_empty() => format!(
                "there is no system `{s}` here; the systems are {} (by these names or in \
                 snake case: {})",
                names.join(", "),
                all.names().iter().map(snake).collect::<Vec<_>>().join(", ")
            ),
            Some(s) => format!("there is no system `{s}` here, nor any other"),
            None => "there is no system here".to_string(),
        };
        return Err(vec![front::Diagnostic {
            line: 0,
            column: 0,
            end_column: 0,
            message,
        }]);
    };
    let front = all.front(index);
    let warnings = front.warning_diagnostics();
    // Lines and columns now, on the thread that read the text (its spans are this thread's).
    let places = front
        .places
        .iter()
        .map(|(name, span)| (name.clone(), front::Diagnostic::at(*span, String::new())))
        .collect();
    let file = ModelFile {
        graph: Graph::from_ir(&front.optimized),
        scene: front.scene.unwrap_or_default(),
        places: Places(places),
        source: source.to_string(),
        system: front.system.name.to_string(),
    };
    Ok((file, warnings))
}

/// The most characters of a source line a report shows: around the culprit of a longer one,
/// with `…` for the rest (a 10 MB line is not echoed whole, nor underlined).
const SHOWN_LINE: usize = 160;

/// Every diagnostic as `error: message` (or `warning: …`) with `name:line:col`, the line and
/// a caret.
pub fn report(
    name: &str,
    source: &str,
    diagnostics: &[front::Diagnostic],
    severity: Severity,
) -> String {
    let config = term::Config::default();
    let mut out = String::new();
    for d in diagnostics.iter().take(MAX_SHOWN) {
        if d.line == 0 {
            // A mistake of the whole model, with no one place.
            let kind = match severity {
                Severity::Warning => "warning",
                _ => "error",
            };
            out += &format!("{kind}: {name}: {}\n", d.message);
            continue;
        }
        let (shown, start, end) = clipped(source, d);
        let file = SimpleFile::new(name, shown.as_ref());
        let diagnostic = Diagnostic::new(severity)
            .with_message(&d.message)
            .with_labels(vec![Label::primary((), start..end)]);
        match term::emit_into_string(&config, &file, &diagnostic) {
            Ok(s) if matches!(shown, std::borrow::Cow::Borrowed(_)) => out += &s,
            Ok(s) => {
                // The place as the whole line counts it, not the shown part.
                let shown_at = format!("{name}:{}:", d.line);
                out += &match s.find(&shown_at) {
                    Some(i) => {
                        let rest = &s[i + shown_at.len()..];
                        let digits = rest.find(|c: char| !c.is_ascii_digit()).unwrap_or(0);
                        format!("{}{shown_at}{}{}", &s[..i], d.column, &rest[digits..])
                    }
                    None => s,
                }
            }
            Err(_) => out += &format!("{name}:{}:{}: {}\n", d.line, d.column, d.message),
        }
    }
    if diagnostics.len() > MAX_SHOWN {
        out += &format!(
            "… and {} more (the first {MAX_SHOWN} are shown)\n\n",
            diagnostics.len() - MAX_SHOWN
        );
    }
    out
}

/// The most mistakes a report shows (each is found in the file's text anew: 20 000 of them
/// in a 1 MB file took 18 s to show).
pub const MAX_SHOWN: usize = 50;

/// The source a report shows for `d` (its line clipped to [`SHOWN_LINE`] characters around the
/// culprit where it is longer), and the culprit's byte range in it.
fn clipped<'a>(
    source: &'a str,
    d: &front::Diagnostic,
) -> (std::borrow::Cow<'a, str>, usize, usize) {
    let line_start = byte_offset(source, d.line, 1);
    let line_end = source[line_start..]
        .find('\n')
        .map_or(source.len(), |n| line_start + n);
    let line = &source[line_start..line_end];
    let chars = line.chars().count();
    let (column, end_column) = (d.column.max(1), d.end_column.max(d.column).max(1));
    if chars <= SHOWN_LINE {
        let start = byte_offset(source, d.line, column);
        let end = byte_offset(source, d.line, end_column + 1).max(start + 1);
        let end = end.min(source.len()).max(start);
        return (std::borrow::Cow::Borrowed(source), start, end);
    }
    // A window from a little before the culprit (from the line's start where it is near
    // it), at most SHOWN_LINE characters.
    let from = if column <= SHOWN_LINE / 2 {
        1
    } else {
        column - SHOWN_LINE / 4
    };
    let to = (from + SHOWN_LINE).min(chars + 1);
    let part: String = line.chars().skip(from - 1).take(to - from).collect();
    let before = if from > 1 { "…" } else { "" };
    let after = if to <= chars { "…" } else { "" };
    let shown_line = format!("{before}{part}{after}");
    // The culprit within the window (in characters of the shown line), at least one.
    let lead = before.chars().count();
    let c0 = lead + (column - from);
    let c1 = (lead + (end_column.min(to - 1)).saturating_sub(from) + 1).max(c0 + 1);
    let byte_at = |c: usize| {
        shown_line
            .char_indices()
            .nth(c)
            .map_or(shown_line.len(), |(b, _)| b)
    };
    let (b0, b1) = (byte_at(c0), byte_at(c1));
    let shown = format!(
        "{}{shown_line}{}",
        &source[..line_start],
        &source[line_end..]
    );
    (
        std::borrow::Cow::Owned(shown),
        line_start + b0,
        line_start + b1,
    )
}

/// The byte offset of 1-based `line` and 1-based character `column` in `source` (clamped to
/// the line's end).
fn byte_offset(source: &str, line: usize, column: usize) -> usize {
    let mut offset = 0;
    for (i, l) in source.split_inclusive('\n').enumerate() {
        if i + 1 == line {
            let within: usize = l
                .char_indices()
                .nth(column.saturating_sub(1))
                .map_or(l.trim_end_matches('\n').len(), |(b, _)| b);
            return offset + within;
        }
        offset += l.len();
    }
    source.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_count_characters_not_bytes() {
        let s = "ab\nçd e\n";
        assert_eq!(byte_offset(s, 1, 1), 0);
        assert_eq!(byte_offset(s, 2, 1), 3);
        assert_eq!(byte_offset(s, 2, 2), 5);
        assert_eq!(byte_offset(s, 9, 1), s.len());
    }
}
