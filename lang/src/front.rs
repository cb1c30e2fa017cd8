//! The front end as one call: tokens (from `pl_system!`) or source text (a model file) →
//! parse → lower → check → optimize. Every error found is returned, each once, at its span.

use crate::errors::Errors;
use crate::{ast, check, compose, ir, lower, optimize, scene};
use proc_macro2::{Span, TokenStream};

/// A model that passed every check, optimized.
pub struct Front {
    /// The model as written (the macro emits its attributes, visibility and name).
    pub system: ast::System,
    /// The optimized IR: what both emitted forms and model files render.
    pub optimized: ir::Graph,
    /// The IR with derivatives but nothing else optimized (for the benchmarks).
    pub unoptimized: ir::Graph,
    /// Unreachable named nodes, where they are written.
    pub warnings: Vec<(Span, String)>,
    /// Where each node of the model is written, by its name in the IR (an inline node's is
    /// its expression; a used system's nodes', the use): errors found when the model is built
    /// name a node, and are shown here.
    pub places: Vec<(String, Span)>,
    /// The `scene { … }` block, evaluated, if there is one.
    pub scene: Option<ir::Scene>,
    /// The nonlinear T-nodes the optimizer sank into the nonlinear ones below them, by name
    /// ([`crate::sink`]).
    pub sunk: Vec<String>,
}

/// Compiles a `pub system Name { … }` item, or several: the last one (the model a file
/// describes; the others are systems it may use). See [`compile_all`].
pub fn compile(input: TokenStream) -> syn::Result<Front> {
    Ok(compile_all(input)?
        .pop()
        .expect("a file holds at least one system"))
}

/// Compiles every system of a file, in the order written. A system may use any other as a
/// node; each is lowered after the systems it uses, and a used system's graph goes into the
/// user's graph (once). Every error of every system is returned, each once.
pub fn compile_all(input: TokenStream) -> syn::Result<Vec<Front>> {
    let mut lowered = lower_all(input)?;
    Ok((0..lowered.len()).map(|i| lowered.front(i)).collect())
}

/// Every system of a file lowered and checked, each as its own part (see [`lower::Part`]):
/// the whole model of a system, optimized, is made only when asked for ([`Lowered::front`]).
pub struct Lowered {
    systems: Vec<Option<ast::System>>,
    names: Vec<String>,
    parts: lower::Systems,
    scenes: Vec<Option<ir::Scene>>,
}

impl Lowered {
    /// How many systems the file holds.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The systems' names, in the order written.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// System `i` compiled: its whole model (the systems it uses in it), optimized. Made once
    /// a system: it takes the system's syntax tree.
    pub fn front(&mut self, i: usize) -> Front {
        let system = self.systems[i]
            .take()
            .expect("each system's front is made once");
        let part = self.parts[&self.names[i]]
            .as_ref()
            .expect("no errors, so every system was lowered");
        let (lowered, spans) = compose::flatten(part, &self.parts);
        let optimized = optimize::optimize(&lowered);
        let unoptimized = optimize::with_derivatives(&lowered);
        let sunk = optimized
            .sunk
            .iter()
            .map(|n| ir::user_node(n).to_string())
            .collect();
        let warnings = optimized
            .warnings
            .into_iter()
            .map(|(node, message)| (spans.node[node], message))
            .collect();
        let places = lowered
            .nodes
            .iter()
            .zip(&spans.node)
            .map(|(n, s)| (n.name.clone(), *s))
            .collect();
        Front {
            system,
            optimized: optimized.model,
            unoptimized,
            warnings,
            places,
            scene: self.scenes[i].take(),
            sunk,
        }
    }
}

/// Lowers and checks every system of a file, in the order written (see [`compile_all`]);
/// every error of every system is returned, each once.
pub fn lower_all(input: TokenStream) -> syn::Result<Lowered> {
    crate::parse::check_depth(input.clone())?;
    let file: ast::File = syn::parse2(input)?;
    let mut errors = Errors::default();
    let mut duplicate = false;
    for (i, s) in file.systems.iter().enumerate() {
        if file.systems[..i].iter().any(|t| t.name == s.name) {
            errors.error(s.name.span(), format!("duplicate system `{}`", s.name));
            duplicate = true;
        }
    }
    if duplicate {
        return Err(errors.into_result().expect_err("an error was reported"));
    }
    let order = compose::order(&file.systems, &mut errors);
    // Systems on a circle are left out of the order: known, but not lowered.
    let mut parts: lower::Systems = file
        .systems
        .iter()
        .map(|s| (s.name.to_string(), None))
        .collect();
    for i in order {
        let sys = &file.systems[i];
        let mut own = Errors::default();
        let part = lower::lower(sys, &parts, &mut own);
        if let Some(p) = &part {
            check::check(&p.model, &p.spans, &mut own);
        }
        let ok = own.is_empty();
        errors.extend(own);
        if ok {
            parts.insert(sys.name.to_string(), part);
        }
    }
    let scenes: Vec<Option<ir::Scene>> = file
        .systems
        .iter()
        .map(|s| {
            s.scene
                .as_ref()
                .map(|block| scene::lower(block, &mut errors))
        })
        .collect();
    errors.into_result()?;
    let names = file.systems.iter().map(|s| s.name.to_string()).collect();
    Ok(Lowered {
        systems: file.systems.into_iter().map(Some).collect(),
        names,
        parts,
        scenes,
    })
}

/// A mistake in a model file: where (1-based line, 1-based column in characters) and what.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    pub line: usize,
    pub column: usize,
    /// The last character the mistake covers on its first line (1-based, inclusive).
    pub end_column: usize,
    pub message: String,
}

impl Diagnostic {
    /// `message` at `span` (whose lines and columns are meaningful only outside a procedural
    /// macro, on the thread that read the text).
    pub fn at(span: Span, message: String) -> Diagnostic {
        let (start, end) = (span.start(), span.end());
        let end_column = if end.line == start.line && end.column > start.column {
            end.column
        } else {
            start.column + 1
        };
        Diagnostic {
            line: start.line,
            column: start.column + 1,
            end_column,
            message,
        }
    }
}

impl Front {
    /// The warnings as diagnostics (for a model file; lines and columns are meaningful only
    /// outside a procedural macro).
    pub fn warning_diagnostics(&self) -> Vec<Diagnostic> {
        self.warnings
            .iter()
            .map(|(span, message)| Diagnostic::at(*span, message.clone()))
            .collect()
    }
}

/// Compiles the text of a model file (what goes inside `pl_system! { … }`): its last system,
/// the model the file describes. Outside a procedural macro, spans carry their line and
/// column in `source`.
pub fn compile_source(source: &str) -> Result<Front, Vec<Diagnostic>> {
    Ok(compile_source_all(source)?
        .pop()
        .expect("a file holds at least one system"))
}

/// Every system of a model file, in the order written (see [`compile_all`]).
pub fn compile_source_all(source: &str) -> Result<Vec<Front>, Vec<Diagnostic>> {
    let mut lowered = lower_source(source)?;
    Ok((0..lowered.len()).map(|i| lowered.front(i)).collect())
}

/// Every system of a model file lowered and checked (see [`lower_all`]): compile the one
/// wanted with [`Lowered::front`].
pub fn lower_source(source: &str) -> Result<Lowered, Vec<Diagnostic>> {
    let tokens: TokenStream = source.parse().map_err(|e: proc_macro2::LexError| {
        vec![Diagnostic::at(e.span(), format!("cannot read this: {e}"))]
    })?;
    lower_all(tokens).map_err(|e| {
        e.into_iter()
            .map(|e| Diagnostic::at(e.span(), e.to_string()))
            .collect()
    })
}
