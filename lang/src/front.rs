//! The front end as one call: tokens (from `pl_system!`) or source text (a model file) →
//! parse → lower → check → optimize. Every error found is returned, each once, at its span.

use crate::errors::Errors;
use crate::{ast, check, ir, lower, optimize, scene};
use proc_macro2::{Span, TokenStream};

/// A model that passed every check, optimized.
pub struct Front {
    /// The model as written (the macro emits its attributes, visibility and name).
    pub system: ast::System,
    /// The optimized IR: what both emitted forms and model files render.
    pub optimized: ir::Model,
    /// The IR with derivatives but nothing else optimized (for the benchmarks).
    pub unoptimized: ir::Model,
    /// Unreachable named nodes, where they are written.
    pub warnings: Vec<(Span, String)>,
    /// The `scene { … }` block, evaluated, if there is one.
    pub scene: Option<ir::Scene>,
}

/// Compiles a `pub system Name { … }` item.
pub fn compile(input: TokenStream) -> syn::Result<Front> {
    let system: ast::System = syn::parse2(input)?;
    let mut errors = Errors::default();
    let lowered = lower::lower(&system, &mut errors);
    if let Some((m, spans)) = &lowered {
        check::check(m, spans, &mut errors);
    }
    let scene = system
        .scene
        .as_ref()
        .map(|block| scene::lower(block, &mut errors));
    errors.into_result()?;
    let (lowered, spans) = lowered.expect("no errors, so the model was lowered");
    let optimized = optimize::optimize(&lowered);
    let unoptimized = optimize::with_derivatives(&lowered);
    let warnings = optimized
        .warnings
        .into_iter()
        .map(|(node, message)| (spans.node[node], message))
        .collect();
    Ok(Front {
        system,
        optimized: optimized.model,
        unoptimized,
        warnings,
        scene,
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
    fn at(span: Span, message: String) -> Diagnostic {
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

/// Compiles the text of a model file (what goes inside `pl_system! { … }`). Outside a
/// procedural macro, spans carry their line and column in `source`.
pub fn compile_source(source: &str) -> Result<Front, Vec<Diagnostic>> {
    let tokens: TokenStream = source.parse().map_err(|e: proc_macro2::LexError| {
        vec![Diagnostic::at(e.span(), format!("cannot read this: {e}"))]
    })?;
    compile(tokens).map_err(|e| {
        e.into_iter()
            .map(|e| Diagnostic::at(e.span(), e.to_string()))
            .collect()
    })
}
