//! `pl_system!(file = "…")`: a model file compiled into a specialized renderer. The file is
//! checked by the same front end that `nlcsg render file.nlcsg` uses, with its own line and
//! column in every message, then compiled as if it were written inline.

use proc_macro2::{Span, TokenStream, TokenTree};
use quote::quote;

pub struct FileArgs {
    path: String,
    span: Span,
    runtime: Option<TokenStream>,
}

impl FileArgs {
    /// `file = "path"` optionally followed by `, runtime = path`; `None` for an inline model.
    pub fn parse(input: &TokenStream) -> Option<FileArgs> {
        let tokens: Vec<TokenTree> = input.clone().into_iter().collect();
        match tokens.as_slice() {
            [TokenTree::Ident(f), TokenTree::Punct(eq), TokenTree::Literal(lit), rest @ ..]
                if f == "file" && eq.as_char() == '=' =>
            {
                let path = syn_free_string(&lit.to_string())?;
                let runtime = match rest {
                    [] => None,
                    [TokenTree::Punct(c), TokenTree::Ident(r), TokenTree::Punct(eq), path @ ..]
                        if c.as_char() == ',' && r == "runtime" && eq.as_char() == '=' =>
                    {
                        Some(path.iter().cloned().collect())
                    }
                    _ => return None,
                };
                Some(FileArgs {
                    path,
                    span: lit.span(),
                    runtime,
                })
            }
            _ => None,
        }
    }
}

/// The contents of a plain string literal (`"…"`, no escapes beyond `\\` and `\"`).
fn syn_free_string(lit: &str) -> Option<String> {
    let inner = lit.strip_prefix('"')?.strip_suffix('"')?;
    Some(inner.replace("\\\"", "\"").replace("\\\\", "\\"))
}

pub fn generate(args: FileArgs) -> TokenStream {
    let error = |message: String| {
        let m = message.as_str();
        quote::quote_spanned!(args.span=> ::core::compile_error!(#m);)
    };
    let dir = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into());
    let full = std::path::Path::new(&dir).join(&args.path);
    let source = match std::fs::read_to_string(&full) {
        Ok(s) => s,
        Err(e) => return error(format!("cannot read {}: {e}", full.display())),
    };
    // The files it uses (`use "palm.nlcsg";`), each read beside the file that uses it, put
    // before it; every message says the file and line it is in.
    let mut read: Vec<std::path::PathBuf> = vec![];
    let at = |p: &std::path::Path| {
        std::fs::canonicalize(p)
            .map_or_else(|_| p.display().to_string(), |c| c.display().to_string())
    };
    let gathered =
        nlcsg_lang::imports::gather(&at(&full), &args.path, &source, &mut |from, path| {
            let base = if from == args.path {
                full.parent().map(|p| p.to_path_buf()).unwrap_or_default()
            } else {
                std::path::Path::new(&dir)
                    .join(from)
                    .parent()
                    .map(|p| p.to_path_buf())
                    .unwrap_or_default()
            };
            let used = base.join(path);
            let text =
                std::fs::read_to_string(&used).map_err(|e| format!("cannot read `{path}`: {e}"))?;
            let name = used
                .strip_prefix(&dir)
                .unwrap_or(&used)
                .display()
                .to_string();
            read.push(used.clone());
            Ok((at(&used), name, text))
        });
    let sources = match gathered {
        Ok(s) => s,
        Err(e) => return error(format!("{}:{}:{}: {}", e.file, e.line, e.column, e.message)),
    };
    // Check with spans that know their line and column in the file, then compile with the
    // compiler's own tokens.
    proc_macro2::fallback::force();
    let checked = nlcsg_lang::front::compile_source_all(&sources.text).map(|_| ());
    proc_macro2::fallback::unforce();
    if let Err(diagnostics) = checked {
        return diagnostics
            .iter()
            .map(|d| {
                let (file, line) = sources.locate(d.line.max(1));
                error(format!("{}:{line}:{}: {}", file.name, d.column, d.message))
            })
            .collect();
    }
    let tokens: TokenStream = match sources.text.parse() {
        Ok(t) => t,
        Err(e) => return error(format!("{}: {e}", args.path)),
    };
    let mut systems = match nlcsg_lang::front::compile_all(tokens) {
        Ok(f) => f,
        Err(e) => return e.to_compile_error(),
    };
    let tracked: Vec<String> = std::iter::once(full.display().to_string())
        .chain(read.iter().map(|p| p.display().to_string()))
        .collect();
    let mut model = TokenStream::new();
    for front in &mut systems {
        if let Some(rt) = &args.runtime {
            front.system.runtime = Some(rt.clone());
        }
        model.extend(crate::emit(front));
    }
    quote! {
        // Rebuild when the file, or one it uses, changes.
        #(const _: &[u8] = ::core::include_bytes!(#tracked);)*
        #model
    }
}
