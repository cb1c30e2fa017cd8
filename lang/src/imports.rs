//! `use "palm.nlcsg";` at the top of a model file: the systems of another file, usable as
//! nodes as if they were written before this file's own. Resolved on the text, before parsing:
//! the files are put one after another, each once however many use it (files used by used
//! files first), and every line of the whole is traced back to its file and line, so that a
//! mistake anywhere is reported where it is written. A circle of uses is an error at the use
//! that closes it. Reading a file is the caller's (`load`): the command line reads them beside
//! the file that uses them, the macro beside the crate's manifest.

/// One file of a model's text, and where its lines are in the whole.
#[derive(Clone, Debug)]
pub struct SourceFile {
    /// As the caller names it (a path).
    pub name: String,
    /// What makes it this file and no other, however it is reached (a canonical path).
    pub id: String,
    pub text: String,
    /// Its first line's number in the whole (1-based).
    pub first_line: usize,
}

/// The whole text of a model file and the files it uses, in the order they are put together.
#[derive(Clone, Debug)]
pub struct Sources {
    pub text: String,
    /// The files, the used ones first; the model file itself last.
    pub files: Vec<SourceFile>,
}

/// A mistake in a `use` line: in the file named `file`, at a 1-based line and column.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UseError {
    pub file: String,
    pub line: usize,
    pub column: usize,
    pub message: String,
}

/// The most files one model may be put together from.
pub const MAX_FILES: usize = 256;

impl Sources {
    /// The file that line `line` of the whole (1-based) is in, and its line there.
    pub fn locate(&self, line: usize) -> (&SourceFile, usize) {
        let at = self
            .files
            .iter()
            .rposition(|f| f.first_line <= line)
            .unwrap_or(0);
        let f = &self.files[at];
        (f, line + 1 - f.first_line)
    }

    /// The model file itself (the last).
    pub fn main(&self) -> &SourceFile {
        self.files.last().expect("a model has its own file")
    }
}

/// The `use "…";` lines at the head of `text` (before anything else but blank lines and `//`
/// comments): each path as written, its line and column, and `text` with those lines blanked
/// (so every other line and column stays where it is).
fn uses(text: &str) -> (Vec<(String, usize, usize)>, String) {
    let mut found = vec![];
    let mut out = String::with_capacity(text.len());
    let mut head = true;
    for (i, line) in text.split_inclusive('\n').enumerate() {
        let t = line.trim_start();
        if head {
            if let Some(rest) = t.strip_prefix("use ").map(str::trim_start) {
                let quoted = rest
                    .strip_prefix('"')
                    .and_then(|r| r.split_once('"'))
                    .filter(|(_, after)| after.trim_start().starts_with(';'));
                if let Some((path, after)) = quoted {
                    let rest_after = after.trim_start()[1..].trim();
                    if rest_after.is_empty() || rest_after.starts_with("//") {
                        let column = line.len() - t.len() + 1;
                        found.push((path.to_string(), i + 1, column));
                        out.extend(line.chars().map(|c| if c == '\n' { '\n' } else { ' ' }));
                        continue;
                    }
                }
            }
            let comment = t.starts_with("//") && !t.starts_with("///");
            if !(t.is_empty() || comment) {
                head = false;
            }
        }
        out.push_str(line);
    }
    (found, out)
}

/// What a model's files are read by: `load(from, path)` reads `path` as written in the file
/// named `from`, and gives the file's id, name and text (see [`SourceFile`]).
pub type Load<'a> = dyn FnMut(&str, &str) -> Result<(String, String, String), String> + 'a;

/// The model file `name` (id `id`) holding `text`, with every file it uses (and they use) put
/// before it, each read by `load`.
pub fn gather(id: &str, name: &str, text: &str, load: &mut Load) -> Result<Sources, UseError> {
    let mut files: Vec<SourceFile> = vec![];
    // Depth first, each file once: its uses, then itself. `open` holds the files on the way
    // (by id).
    let mut open: Vec<String> = vec![];
    fn visit(
        (id, name, text): (&str, &str, &str),
        files: &mut Vec<SourceFile>,
        open: &mut Vec<String>,
        load: &mut Load,
    ) -> Result<(), UseError> {
        let (used, blanked) = uses(text);
        open.push(id.to_string());
        for (path, line, column) in used {
            let at = |message: String| UseError {
                file: name.to_string(),
                line,
                column,
                message,
            };
            let (used_id, used_name, used_text) = load(name, &path).map_err(at)?;
            if open.contains(&used_id) {
                return Err(at(format!(
                    "`{path}` uses, through the files it uses, this file itself: files may not \
                     use each other in a circle"
                )));
            }
            if files.iter().any(|f| f.id == used_id) {
                continue;
            }
            if files.len() + open.len() >= MAX_FILES {
                return Err(at(format!(
                    "a model may be put together from at most {MAX_FILES} files"
                )));
            }
            visit((&used_id, &used_name, &used_text), files, open, load)?;
        }
        open.pop();
        files.push(SourceFile {
            name: name.to_string(),
            id: id.to_string(),
            text: blanked,
            first_line: 0,
        });
        Ok(())
    }
    visit((id, name, text), &mut files, &mut open, load)?;
    let mut whole = String::new();
    let mut line = 1;
    for f in &mut files {
        f.first_line = line;
        whole.push_str(&f.text);
        if !f.text.ends_with('\n') {
            whole.push('\n');
        }
        line += f.text.lines().count().max(1);
        if f.text.is_empty() {
            // An empty file still takes its one (empty) line.
            whole.push('\n');
        }
    }
    Ok(Sources { text: whole, files })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn files() -> impl FnMut(&str, &str) -> Result<(String, String, String), String> {
        |_, path| {
            let text = match path {
                "a.nlcsg" => "use \"b.nlcsg\";\nsystem A {}\n",
                "b.nlcsg" => "system B {}\n",
                "loop.nlcsg" => "use \"main\";\n",
                "main" => "",
                other => return Err(format!("cannot read {other}")),
            };
            Ok((path.to_string(), path.to_string(), text.to_string()))
        }
    }

    #[test]
    fn used_files_come_first_each_once_and_lines_trace_back() {
        let main = "// a grove\nuse \"a.nlcsg\";\nuse \"b.nlcsg\";\n\nsystem M {}\n";
        let s = gather("main", "main", main, &mut files()).unwrap();
        let names: Vec<&str> = s.files.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["b.nlcsg", "a.nlcsg", "main"]);
        assert_eq!(
            s.text.lines().filter(|l| l.starts_with("system")).count(),
            3,
            "{}",
            s.text
        );
        // Each line of the whole is found in its file, at its own line.
        for (i, l) in s.text.lines().enumerate() {
            let (f, at) = s.locate(i + 1);
            assert_eq!(f.text.lines().nth(at - 1), Some(l), "line {}", i + 1);
        }
        // The `use` lines are blanked, every other column kept.
        assert_eq!(s.main().text.lines().nth(1).map(str::trim), Some(""));
        assert_eq!(s.main().text.lines().nth(4), Some("system M {}"));
    }

    #[test]
    fn a_circle_or_a_missing_file_is_an_error_at_its_use() {
        let e = gather("main", "main", "use \"loop.nlcsg\";\n", &mut files()).unwrap_err();
        assert_eq!((e.file.as_str(), e.line), ("loop.nlcsg", 1));
        assert!(e.message.contains("circle"), "{}", e.message);
        let e = gather("main", "main", "\n  use \"nope.nlcsg\";\n", &mut files()).unwrap_err();
        assert_eq!((e.line, e.column), (2, 3));
        assert!(e.message.contains("cannot read nope.nlcsg"));
        // A `use` after the first system is not a use: the parser says what it is.
        let s = gather(
            "main",
            "main",
            "system A {}\nuse \"b.nlcsg\";\n",
            &mut files(),
        )
        .unwrap();
        assert_eq!(s.files.len(), 1);
    }
}
