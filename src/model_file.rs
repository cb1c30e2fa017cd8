//! Model files (`.nlcsg`) read at run time: the language crate's front end, the runtime's graph,
//! and every mistake reported as `file:line:col` with the line and a caret under the culprit.
//! A model file may use the systems of other files (`use "palm.nlcsg";` at its head, read
//! beside it: `nlcsg_lang::imports`); a mistake in one of them is reported in that file.

use crate::usage::{CliError as Error, CliResult as Result};
use codespan_reporting::diagnostic::{Diagnostic, Label, Severity};
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term;
use nlcsg_lang::front;
use nlcsg_lang::imports::{self, Sources};
use nlcsg_runtime::error::Error as RtError;
use nlcsg_runtime::graph::Graph;
use std::path::Path;

/// A model file, compiled for the interpreter.
pub struct ModelFile {
    pub graph: Graph,
    /// What the file's `scene { … }` block says.
    pub scene: nlcsg_lang::ir::Scene,
    /// Where each node of the graph is written, by name.
    pub places: Places,
    /// The text it was read from, as written.
    pub source: String,
    /// Its text with the files it uses, as read: where `places` and mistakes are.
    pub sources: Sources,
    /// The system's name as written (`Palm`; the graph's is its snake case, `palm`).
    pub system: String,
    /// The nonlinear transforms the optimizer sank into the nonlinear ones below them.
    pub sunk: Vec<String>,
}

impl ModelFile {
    /// `e`, an error building this file's model, placed at its node (see [`Places::placed`]).
    pub fn placed(&self, e: RtError) -> RtError {
        self.places.placed(&self.sources, e)
    }
}

/// Mistakes found reading a model file (their lines and columns in the whole of its text
/// and the files it uses), with that text.
#[derive(Debug)]
pub struct Mistakes {
    pub sources: Sources,
    pub list: Vec<front::Diagnostic>,
}

impl Mistakes {
    /// Mistakes of the text `sources`.
    pub fn new(sources: Sources, list: Vec<front::Diagnostic>) -> Mistakes {
        Mistakes { sources, list }
    }

    /// Each at its file, line and column, with the line and a caret.
    pub fn report(&self, severity: Severity) -> String {
        report_in(&self.sources, &self.list, severity)
    }

    /// The mistakes as lines and columns of the model file itself (what an editor of it
    /// marks): one in a file it uses is said at line 0, with its file, line and column.
    pub fn in_main(&self) -> Vec<front::Diagnostic> {
        self.list
            .iter()
            .map(|d| in_main(&self.sources, d))
            .collect()
    }
}

/// `d` (of the whole text) as a line and column of the model file itself, or at line 0 with
/// its file, line and column said, when it is in a file the model file uses.
pub fn in_main(sources: &Sources, d: &front::Diagnostic) -> front::Diagnostic {
    if d.line == 0 {
        return d.clone();
    }
    let main = sources.main().name.clone();
    let (file, line) = sources.locate(d.line);
    if file.name == main {
        return front::Diagnostic { line, ..d.clone() };
    }
    front::Diagnostic {
        line: 0,
        column: 0,
        end_column: 0,
        message: format!("{}:{line}:{}: {}", file.name, d.column, d.message),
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
    pub fn mistake(&self, e: &RtError) -> front::Diagnostic {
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

    /// `e`, an error building the model of the text `sources`, as its mistake: reported at its
    /// node's file, line and column with the line and a caret, when it names a node.
    pub fn placed(&self, sources: &Sources, e: RtError) -> RtError {
        let mistake = self.mistake(&e);
        if mistake.line == 0 {
            return e;
        }
        RtError::ModelFile {
            path: sources.main().name.clone(),
            count: 1,
            report: report_in(sources, &[mistake], Severity::Error),
        }
    }
}

/// The largest model file read (and the most all the files a model uses may hold together).
pub const MAX_FILE_BYTES: u64 = 4 << 20;

/// Whether `name` on the command line means a file rather than a built-in model.
pub fn is_path(name: &str) -> bool {
    name.ends_with(".nlcsg") || name.contains('/') || name.contains(std::path::MAIN_SEPARATOR)
}

/// The text of the model file at `path`, refused past [`MAX_FILE_BYTES`] before it is read.
fn read(path: &Path) -> std::result::Result<String, String> {
    let size = std::fs::metadata(path).map_err(|e| e.to_string())?.len();
    if size > MAX_FILE_BYTES {
        return Err(format!(
            "{size} bytes, more than the {MAX_FILE_BYTES} a model file may have (reading one \
             takes about 200 bytes of memory per byte of text: a union of a million spheres, \
             16 MB, took 3.4 GB); give repeated parts a name, or write them as a `repeat`"
        ));
    }
    std::fs::read_to_string(path).map_err(|e| e.to_string())
}

/// Reads, checks and compiles the model file at `path`: its system named `system` (by its
/// name or the snake-case name the CLI shows), or without one the file's last system.
pub fn load(path: &Path, system: Option<&str>) -> Result<ModelFile> {
    let name = path.display().to_string();
    let source = read(path).map_err(|message| RtError::Io {
        path: name.clone(),
        message,
    })?;
    let dir = path.parent().unwrap_or(Path::new(""));
    match check_in(&name, &source, dir, system) {
        Ok((file, warnings)) => {
            if !warnings.is_empty() {
                eprint!("{}", report_in(&file.sources, &warnings, Severity::Warning));
            }
            Ok(file)
        }
        // A mistake with no place in the text (no system of that name): one line.
        Err(m) if m.list.iter().all(|m| m.line == 0) => Err(Error::Usage(format!(
            "{name}: {}",
            m.list
                .iter()
                .map(|m| m.message.as_str())
                .collect::<Vec<_>>()
                .join("; ")
        ))),
        Err(m) => Err(RtError::ModelFile {
            path: name.clone(),
            count: m.list.len(),
            report: m.report(Severity::Error),
        }
        .into()),
    }
}

/// The stack the front end reads a model file on. It recurses along what it reads: the
/// language crate refuses text that nests past what it can read on the compiler's stack
/// ([`nlcsg_lang::MAX_PARSE_DEPTH`]), and the compiler's stack is what `pl_system!` has,
/// while a model file may be read on any thread (a server's, say, of 2 MiB). On a stack of its
/// own, this large, anything the language lets through is read with room to spare, whatever the
/// calling thread's. (Only what is used of it is ever backed by memory.)
const FRONT_STACK: usize = 256 << 20;

/// [`check_in`] for a text of no file: the files it uses are read from the current folder.
pub fn check(
    source: &str,
    system: Option<&str>,
) -> std::result::Result<(ModelFile, Vec<front::Diagnostic>), Mistakes> {
    check_in("model", source, Path::new(""), system)
}

/// The front end on the text `source` of model file `name` (the files it uses are read from
/// `dir`, and theirs beside them): its system named `system` (or its last) compiled for the
/// interpreter, with the warnings; or every mistake, each at its file, line and column. Runs
/// on a thread with a stack of its own ([`FRONT_STACK`]).
pub fn check_in(
    name: &str,
    source: &str,
    dir: &Path,
    system: Option<&str>,
) -> std::result::Result<(ModelFile, Vec<front::Diagnostic>), Mistakes> {
    let sources = gather(name, source, dir)?;
    std::thread::scope(|scope| {
        let reader = std::thread::Builder::new()
            .name("nlcsg model file".into())
            .stack_size(FRONT_STACK)
            .spawn_scoped(scope, || check_here(source, &sources, system));
        match reader {
            Ok(reader) => reader
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic)),
            // No thread to be had: read it here, as deep as this thread's stack allows.
            Err(_) => check_here(source, &sources, system),
        }
    })
}

/// The model file's text with the files it uses put before it (`nlcsg_lang::imports`), each
/// read beside the file that uses it; a mistake in a `use` at its place.
fn gather(name: &str, source: &str, dir: &Path) -> std::result::Result<Sources, Mistakes> {
    let mut total = source.len() as u64;
    // A file is known by its canonical path, however it is reached; a text of no file (the
    // preview's) by its name.
    let id = |p: &Path| {
        std::fs::canonicalize(p)
            .map_or_else(|_| p.display().to_string(), |c| c.display().to_string())
    };
    let main_id = id(Path::new(name));
    let found = imports::gather(&main_id, name, source, &mut |from, path| {
        let base = if from == name {
            dir.to_path_buf()
        } else {
            Path::new(from)
                .parent()
                .unwrap_or(Path::new(""))
                .to_path_buf()
        };
        let full = base.join(path);
        let text =
            read(&full).map_err(|e| format!("cannot read `{path}` ({}): {e}", full.display()))?;
        total += text.len() as u64;
        if total > MAX_FILE_BYTES {
            return Err(format!(
                "the files this model uses hold more than the {MAX_FILE_BYTES} bytes a model \
                 may have"
            ));
        }
        Ok((id(&full), full.display().to_string(), text))
    });
    found.map_err(|e| {
        // The mistake in the file it is in, shown there.
        let text = if e.file == name {
            source.to_string()
        } else {
            std::fs::read_to_string(&e.file).unwrap_or_default()
        };
        let sources = Sources {
            text: text.clone(),
            files: vec![imports::SourceFile {
                name: e.file.clone(),
                id: e.file.clone(),
                text,
                first_line: 1,
            }],
        };
        let column = e.column;
        Mistakes::new(
            sources,
            vec![front::Diagnostic {
                line: e.line,
                column,
                end_column: column + 2,
                message: e.message,
            }],
        )
    })
}

/// [`check_in`] on the calling thread.
fn check_here(
    source: &str,
    sources: &Sources,
    system: Option<&str>,
) -> std::result::Result<(ModelFile, Vec<front::Diagnostic>), Mistakes> {
    let fail = |list| Mistakes::new(sources.clone(), list);
    // Every system lowered and checked; only the one wanted is compiled whole.
    let mut all = front::lower_source(&sources.text).map_err(fail)?;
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
        return Err(fail(vec![front::Diagnostic {
            line: 0,
            column: 0,
            end_column: 0,
            message,
        }]));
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
        graph: front.optimized,
        scene: front.scene.unwrap_or_default(),
        places: Places(places),
        source: source.to_string(),
        sources: sources.clone(),
        system: front.system.name.to_string(),
        sunk: front.sunk,
    };
    Ok((file, warnings))
}

/// Every diagnostic of the text `sources` (lines of its whole) as [`report`] shows it, each in
/// the file it is in; the first [`MAX_SHOWN`], and the rest counted.
pub fn report_in(
    sources: &Sources,
    diagnostics: &[front::Diagnostic],
    severity: Severity,
) -> String {
    let mut out = String::new();
    for d in diagnostics.iter().take(MAX_SHOWN) {
        if d.line == 0 {
            out += &report(&sources.main().name, "", std::slice::from_ref(d), severity);
            continue;
        }
        let (file, line) = sources.locate(d.line);
        let local = front::Diagnostic { line, ..d.clone() };
        out += &report(&file.name, &file.text, &[local], severity);
    }
    if diagnostics.len() > MAX_SHOWN {
        out += &format!(
            "… and {} more (the first {MAX_SHOWN} are shown)\n\n",
            diagnostics.len() - MAX_SHOWN
        );
    }
    out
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
