//! Parsing (syn): tokens → [`crate::ast`]. Syntax errors stop here with syn's spans; everything
//! about meaning (names, types, arities) is left to lowering and checking.

use crate::ast::*;
use syn::parse::{Parse, ParseStream};
use syn::punctuated::Punctuated;
use syn::{braced, bracketed, parenthesized, Ident, Result, Token};

mod kw {
    syn::custom_keyword!(system);
    syn::custom_keyword!(param);
    syn::custom_keyword!(root);
    syn::custom_keyword!(node);
    syn::custom_keyword!(transform);
    syn::custom_keyword!(calc);
    syn::custom_keyword!(material);
    syn::custom_keyword!(runtime);
    syn::custom_keyword!(scene);
    syn::custom_keyword!(repeat);
    syn::custom_keyword!(detail);
}

impl Parse for System {
    fn parse(input: ParseStream) -> Result<System> {
        let mut attrs = input.call(syn::Attribute::parse_outer)?;
        let mut runtime = None;
        let mut kept = vec![];
        for a in attrs.drain(..) {
            if a.path().is_ident("runtime") {
                let nv = a.meta.require_name_value()?;
                match &nv.value {
                    syn::Expr::Path(p) => runtime = Some(quote::ToTokens::to_token_stream(&p.path)),
                    other => {
                        return Err(syn::Error::new_spanned(
                            other,
                            "expected a path, like `#[runtime = ::nlcsg_runtime]`",
                        ))
                    }
                }
            } else {
                kept.push(a);
            }
        }
        let vis = input.parse()?;
        input.parse::<kw::system>()?;
        let name: Ident = input.parse()?;
        let body;
        braced!(body in input);
        let mut items = vec![];
        while !body.is_empty() {
            items.push(body.parse()?);
        }
        let scene = if input.peek(kw::scene) {
            Some(input.parse()?)
        } else {
            None
        };
        Ok(System {
            attrs: kept,
            vis,
            name,
            runtime,
            items,
            scene,
        })
    }
}

/// The deepest a model's text may nest, before it is parsed, along any path into its brackets:
/// each bracket counts two, and each prefix sign (a sign not after an operand) since the last
/// `,` or `;` at its level one, a keyword that begins an expression inside another three, and
/// the signs syn recurses deepest on six (generic arguments' `<`, after a name or not, and a
/// closure's or a reference's `|` and `&`). syn reads brackets and prefixes by recursion, and inside
/// `pl_system!` it runs on the compiler's stack, in code built without optimizations: 600
/// brackets deep, 2048 signs in a row, 500 closures or 1000 `return`s in a row overflowed it
/// (and 10 000 brackets the command line's stack). Whatever passes here and nests past
/// [`crate::lower::MAX_NESTING`] is refused after parsing, as it always was.
pub const MAX_PARSE_DEPTH: usize = 2 * crate::lower::MAX_NESTING;

/// The most operators between operands (`a + b + …`) a model's text may have in a row, at one
/// level of its brackets. syn reads them in a loop, but every later stage, and dropping what
/// it read, recurses along the chain; rustc's stack took 5000 without optimizations.
pub const MAX_OPERATORS: usize = 16 * crate::lower::MAX_NESTING;

/// The longest literal a model's text may hold, in characters. syn reads an integer literal in
/// time that grows with the square of its length (a 100 000-digit one took 50 s), and no f64
/// needs this many: the largest finite one has 309 digits, and the exact decimal expansion of
/// any is shorter than 800 characters.
pub const MAX_LITERAL: usize = 1024;

/// Keywords syn reads as the start of an expression inside another: each adds three to the
/// depth [`check_depth`] measures.
const PREFIX_KEYWORDS: [&str; 21] = [
    "return", "break", "yield", "move", "static", "async", "box", "if", "else", "match", "loop",
    "while", "for", "unsafe", "const", "dyn", "impl", "mut", "become", "try", "ref",
];

/// Two-sign operators whose second sign continues the first (it adds nothing of its own).
const PAIRS: [(char, char); 10] = [
    ('&', '&'),
    ('|', '|'),
    ('<', '='),
    ('>', '='),
    ('=', '='),
    ('!', '='),
    ('-', '>'),
    ('=', '>'),
    ('.', '.'),
    (':', ':'),
];

/// What no model can hold, found before parsing: the ways into Rust's type syntax (a cast's
/// `as`, `let`, a closure's `|`), whose recursion the depth [`check_depth`] measures does not
/// bound.
fn not_in_language(token: &proc_macro2::TokenTree, what: &str) -> syn::Error {
    syn::Error::new(
        token.span(),
        format!(
            "{what} is not part of the language: use numbers, parameters, operators and functions"
        ),
    )
}

/// One level of brackets as [`check_depth`] reads it.
struct Level {
    rest: proc_macro2::token_stream::IntoIter,
    /// What its prefixes since its last `,` or `;` add to the depth.
    prefixes: usize,
    /// Its operators between operands since its last `,` or `;`.
    operators: usize,
    /// Whether the last token was an operand (a name, a number, a bracket).
    after_operand: bool,
    /// The last token, when it was a sign joined to the next.
    joined: Option<char>,
}

impl Level {
    fn new(tokens: proc_macro2::TokenStream) -> Level {
        Level {
            rest: tokens.into_iter(),
            prefixes: 0,
            operators: 0,
            after_operand: false,
            joined: None,
        }
    }
}

/// Refuses `tokens` where they nest past [`MAX_PARSE_DEPTH`], chain more than
/// [`MAX_OPERATORS`] operators, or hold a literal longer than [`MAX_LITERAL`], at the first
/// place they do, before anything recurses along them (or reads the literal): walked with an
/// explicit stack.
pub(crate) fn check_depth(tokens: proc_macro2::TokenStream) -> Result<()> {
    use proc_macro2::{Spacing, TokenTree};
    let mut levels = vec![Level::new(tokens)];
    // Every open bracket's two, and every level's prefixes.
    let mut depth = 0;
    while let Some(level) = levels.last_mut() {
        let Some(token) = level.rest.next() else {
            let done = levels.pop().expect("a level is open");
            depth -= done.prefixes + if levels.is_empty() { 0 } else { 2 };
            continue;
        };
        let joined = level.joined.take();
        match &token {
            TokenTree::Group(g) => {
                level.after_operand = true;
                depth += 2;
                levels.push(Level::new(g.stream()));
            }
            TokenTree::Punct(p) if matches!(p.as_char(), ',' | ';') => {
                depth -= level.prefixes;
                (level.prefixes, level.operators, level.after_operand) = (0, 0, false);
            }
            TokenTree::Punct(p) => {
                let c = p.as_char();
                if joined.is_some_and(|j| PAIRS.contains(&(j, c))) {
                    // The second sign of one operator (and the first of no other).
                    continue;
                }
                if c == '|' && p.spacing() == Spacing::Alone {
                    return Err(not_in_language(&token, "`|`"));
                }
                if p.spacing() == Spacing::Joint {
                    level.joined = Some(c);
                }
                if c == '<' {
                    // Generic arguments nest by recursion whether or not they follow a name.
                    level.prefixes += 6;
                    depth += 6;
                    level.after_operand = false;
                } else if level.after_operand {
                    level.operators += 1;
                    level.after_operand = false;
                    if level.operators > MAX_OPERATORS {
                        return Err(syn::Error::new(
                            token.span(),
                            format!(
                                "this is too long to be read (more than {MAX_OPERATORS} \
                                 operators in a row): split an expression with `calc` \
                                 assignments, or give part of a node a name"
                            ),
                        ));
                    }
                } else {
                    let weight = if matches!(c, '|' | '&') { 6 } else { 1 };
                    level.prefixes += weight;
                    depth += weight;
                }
            }
            TokenTree::Ident(i) if i == "as" || i == "let" => {
                return Err(not_in_language(&token, &format!("`{i}`")));
            }
            TokenTree::Ident(i) if PREFIX_KEYWORDS.iter().any(|k| i == k) => {
                level.prefixes += 3;
                level.after_operand = false;
                depth += 3;
            }
            TokenTree::Literal(l) => {
                let chars = l.to_string().chars().count();
                if chars > MAX_LITERAL {
                    return Err(syn::Error::new(
                        token.span(),
                        format!(
                            "this literal is {chars} characters long, more than the \
                             {MAX_LITERAL} any number needs: write a large or small number \
                             with an exponent (`1e300`, `2.5e-8`)"
                        ),
                    ));
                }
                level.after_operand = true;
            }
            TokenTree::Ident(_) => level.after_operand = true,
        }
        if depth > MAX_PARSE_DEPTH {
            return Err(syn::Error::new(
                token.span(),
                format!(
                    "this nests too deep to be read (brackets and prefix operators past \
                     {MAX_PARSE_DEPTH} levels, as the parser counts them): split the \
                     expression with `calc` assignments, or give an inner node a name \
                     (`node part = …;`) and use it by name"
                ),
            ));
        }
    }
    Ok(())
}

impl Parse for File {
    fn parse(input: ParseStream) -> Result<File> {
        let mut systems = vec![input.parse::<System>()?];
        while !input.is_empty() {
            let next = input.fork();
            next.call(syn::Attribute::parse_outer)?;
            next.parse::<syn::Visibility>()?;
            if !next.peek(kw::system) {
                return Err(input.error(
                    "expected the end, or another system: a model file holds systems, each \
                     optionally followed by one `scene { … }` block",
                ));
            }
            systems.push(input.parse()?);
        }
        Ok(File { systems })
    }
}

impl Parse for SceneBlock {
    fn parse(input: ParseStream) -> Result<SceneBlock> {
        let kw: Ident = input.call(syn::ext::IdentExt::parse_any)?;
        let body;
        braced!(body in input);
        let mut entries = vec![];
        while !body.is_empty() {
            let name: Ident = body.parse()?;
            body.parse::<Token![:]>()?;
            entries.push((name, body.parse()?));
            if body.is_empty() {
                break;
            }
            body.parse::<Token![,]>()?;
        }
        Ok(SceneBlock { kw, entries })
    }
}

impl Parse for Item {
    fn parse(input: ParseStream) -> Result<Item> {
        let la = input.lookahead1();
        let item = if la.peek(kw::param) {
            input.parse::<kw::param>()?;
            let name = input.parse()?;
            input.parse::<Token![=]>()?;
            let default = input.parse()?;
            let range = if input.peek(Token![in]) {
                input.parse::<Token![in]>()?;
                let r: syn::Expr = input.parse()?;
                match r {
                    syn::Expr::Range(syn::ExprRange {
                        start: Some(lo),
                        end: Some(hi),
                        ..
                    }) => Some((*lo, *hi)),
                    other => {
                        return Err(syn::Error::new_spanned(
                            other,
                            "expected a range of values, low..high (both ends included)",
                        ))
                    }
                }
            } else {
                None
            };
            Item::Param {
                name,
                default,
                range,
            }
        } else if la.peek(kw::root) {
            input.parse::<kw::root>()?;
            Item::Root {
                name: input.parse()?,
            }
        } else if la.peek(kw::node) {
            input.parse::<kw::node>()?;
            let name = input.parse()?;
            input.parse::<Token![=]>()?;
            Item::Node {
                name,
                body: input.parse()?,
            }
        } else {
            return Err(la.error());
        };
        input.parse::<Token![;]>()?;
        Ok(item)
    }
}

/// `-> child`, or nothing: then the node is a wrapper (if it is named; lowering says so
/// otherwise).
fn parse_child(input: ParseStream) -> Result<Box<NodeExpr>> {
    if !input.peek(Token![->]) {
        return Ok(Box::new(NodeExpr::Hole(input.span())));
    }
    input.parse::<Token![->]>()?;
    Ok(Box::new(input.parse()?))
}

/// The deepest node expressions may nest (each `->`, `{ … }` and branch of an `if` is a level):
/// the parser recurses per level, and inside `pl_system!` it runs on the compiler's stack, in
/// code built without optimizations (a proc-macro's default), which 200 levels overflowed.
pub const MAX_NESTING: usize = 100;

thread_local! {
    /// How deep the node expression being parsed is nested.
    static NESTING: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// One level of nesting, while it lives.
struct Nested;

impl Nested {
    fn enter(input: ParseStream) -> Result<Nested> {
        let depth = NESTING.with(|n| n.get()) + 1;
        if depth > MAX_NESTING {
            return Err(input.error(format!(
                "nodes nested more than {MAX_NESTING} deep (each `->`, `{{ … }}` and `if` \
                 branch is a level): give an inner part a name (`node part = …;`) and use it \
                 by name"
            )));
        }
        NESTING.with(|n| n.set(depth));
        Ok(Nested)
    }
}

impl Drop for Nested {
    fn drop(&mut self) {
        NESTING.with(|n| n.set(n.get() - 1));
    }
}

impl Parse for NodeExpr {
    fn parse(input: ParseStream) -> Result<NodeExpr> {
        let _level = Nested::enter(input)?;
        let node = parse_node(input)?;
        if input.peek(Token![->]) {
            if let NodeExpr::Ref(name) = node {
                input.parse::<Token![->]>()?;
                return Ok(NodeExpr::Apply {
                    name,
                    child: Box::new(input.parse()?),
                });
            }
            let what = match &node {
                NodeExpr::Primitive { name, .. } => format!("`{name}(…)` is a primitive"),
                NodeExpr::Csg { op, .. } => format!("`{op} {{ … }}` is a CSG node"),
                _ => "this node".to_string(),
            };
            return Err(input.error(format!(
                "{what}, and takes no `->`: only `transform [ … ]`, `calc {{ … }}` and \
                 `material {{ … }}` are followed by `-> child`, and a named one written \
                 without a child (`node bark = material {{ … }};`) is applied as `bark -> child`"
            )));
        }
        Ok(node)
    }
}

fn parse_node(input: ParseStream) -> Result<NodeExpr> {
    {
        if input.peek(Token![if]) {
            return parse_if(input);
        }
        if input.peek(Token![for]) || input.peek(Token![while]) || input.peek(Token![loop]) {
            return Err(input.error(
                "a model has no loops: write `repeat i in 0..n { node }` for the union of n copies",
            ));
        }
        if input.peek(kw::repeat) {
            return parse_repeat(input);
        }
        // `detail` followed by a block (a node named `detail` stays a name).
        if input.peek(kw::detail) && input.peek2(syn::token::Brace) {
            return parse_detail(input);
        }
        if input.peek(kw::transform) {
            let kw: Ident = input.call(syn::ext::IdentExt::parse_any)?;
            let list;
            bracketed!(list in input);
            let ops: Punctuated<TransformAst, Token![,]> =
                list.parse_terminated(TransformAst::parse, Token![,])?;
            let child = parse_child(input)?;
            return Ok(NodeExpr::Transform {
                kw,
                ops: ops.into_iter().collect(),
                child,
            });
        }
        if input.peek(kw::calc) {
            let kw: Ident = input.call(syn::ext::IdentExt::parse_any)?;
            let body;
            braced!(body in input);
            let mut assign = vec![];
            while !body.is_empty() {
                let name: Ident = body.parse()?;
                body.parse::<Token![=]>()?;
                let value: syn::Expr = body.parse()?;
                assign.push((name, value));
                if !body.is_empty() {
                    if body.peek(Token![;]) {
                        body.parse::<Token![;]>()?;
                    } else {
                        body.parse::<Token![,]>()?;
                    }
                }
            }
            let child = parse_child(input)?;
            return Ok(NodeExpr::Calc { kw, assign, child });
        }
        if input.peek(kw::material) {
            let kw: Ident = input.call(syn::ext::IdentExt::parse_any)?;
            let body;
            braced!(body in input);
            let mut fields = vec![];
            while !body.is_empty() {
                let name: Ident = body.parse()?;
                body.parse::<Token![:]>()?;
                let value: syn::Expr = body.parse()?;
                fields.push((name, value));
                if !body.is_empty() {
                    body.parse::<Token![,]>()?;
                }
            }
            let child = parse_child(input)?;
            return Ok(NodeExpr::Material { kw, fields, child });
        }
        // `box` is a Rust keyword: accept it (and any identifier) as a name here.
        let name: Ident = input.call(syn::ext::IdentExt::parse_any)?;
        if input.peek(syn::token::Brace) {
            let body;
            braced!(body in input);
            let children: Punctuated<NodeExpr, Token![,]> =
                body.parse_terminated(NodeExpr::parse, Token![,])?;
            return Ok(NodeExpr::Csg {
                op: name,
                children: children.into_iter().collect(),
            });
        }
        if input.peek(syn::token::Paren) && name.to_string().starts_with(char::is_uppercase) {
            let body;
            parenthesized!(body in input);
            let args: Punctuated<Arg, Token![,]> = body.parse_terminated(Arg::parse, Token![,])?;
            return Ok(NodeExpr::Use {
                name,
                args: args.into_iter().collect(),
            });
        }
        if input.peek(syn::token::Paren) {
            let body;
            parenthesized!(body in input);
            let args: Punctuated<syn::Expr, Token![,]> =
                body.parse_terminated(syn::Expr::parse, Token![,])?;
            return Ok(NodeExpr::Primitive {
                name,
                args: args.into_iter().collect(),
            });
        }
        Ok(NodeExpr::Ref(name))
    }
}

fn parse_repeat(input: ParseStream) -> Result<NodeExpr> {
    let kw: Ident = input.call(syn::ext::IdentExt::parse_any)?;
    let var: Ident = input.parse()?;
    input.parse::<Token![in]>()?;
    let range = syn::Expr::parse_without_eager_brace(input)?;
    let usage = "expected a range `a..b` (the index runs from a to b − 1)";
    let (start, end) = match &range {
        syn::Expr::Range(r) => match (&r.start, &r.limits, &r.end) {
            (Some(a), syn::RangeLimits::HalfOpen(_), Some(b)) => ((**a).clone(), (**b).clone()),
            (_, syn::RangeLimits::Closed(_), _) => {
                return Err(syn::Error::new_spanned(
                    &range,
                    "write the range as `a..b` (b is left out); `a..=b` is `a..b + 1`",
                ))
            }
            _ => return Err(syn::Error::new_spanned(&range, usage)),
        },
        other => return Err(syn::Error::new_spanned(other, usage)),
    };
    let body;
    braced!(body in input);
    let node: NodeExpr = body.parse()?;
    if !body.is_empty() {
        return Err(body.error("a `repeat` holds one node; put several in a `union { … }`"));
    }
    Ok(NodeExpr::Repeat {
        kw,
        var,
        start,
        end,
        range: syn::spanned::Spanned::span(&range),
        body: Box::new(node),
    })
}

/// One node in braces, as a branch holds.
fn parse_branch(input: ParseStream) -> Result<NodeExpr> {
    let body;
    braced!(body in input);
    let node: NodeExpr = body.parse()?;
    if !body.is_empty() {
        return Err(body.error("a branch holds one node"));
    }
    Ok(node)
}

fn parse_detail(input: ParseStream) -> Result<NodeExpr> {
    let kw = input.parse::<kw::detail>()?.span;
    let full = parse_branch(input)?;
    if !input.peek(Token![else]) {
        return Err(input.error(
            "expected `else { coarse }` after `detail { full }`: what the part becomes where level \
             of detail finds it small on screen",
        ));
    }
    input.parse::<Token![else]>()?;
    let coarse = parse_branch(input)?;
    Ok(NodeExpr::Detail {
        kw,
        full: Box::new(full),
        coarse: Box::new(coarse),
    })
}

fn parse_if(input: ParseStream) -> Result<NodeExpr> {
    let kw = input.parse::<Token![if]>()?.span;
    let mut branches = vec![];
    loop {
        let cond = syn::Expr::parse_without_eager_brace(input)?;
        branches.push((cond, parse_branch(input)?));
        input.parse::<Token![else]>()?;
        if input.peek(Token![if]) {
            input.parse::<Token![if]>()?;
            continue;
        }
        let otherwise = parse_branch(input)?;
        return Ok(NodeExpr::If {
            kw,
            branches,
            otherwise: Box::new(otherwise),
        });
    }
}

impl Parse for TransformAst {
    fn parse(input: ParseStream) -> Result<TransformAst> {
        let name: Ident = input.parse()?;
        let body;
        let paren = parenthesized!(body in input);
        let args: Punctuated<Arg, Token![,]> = body.parse_terminated(Arg::parse, Token![,])?;
        let span = name.span().join(paren.span.close()).unwrap_or(name.span());
        Ok(TransformAst {
            name,
            args: args.into_iter().collect(),
            span,
        })
    }
}

impl Parse for Arg {
    fn parse(input: ParseStream) -> Result<Arg> {
        let label = if input.peek(Ident) && input.peek2(Token![:]) && !input.peek2(Token![::]) {
            let l: Ident = input.parse()?;
            input.parse::<Token![:]>()?;
            Some(l)
        } else {
            None
        };
        Ok(Arg {
            label,
            value: input.parse()?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use quote::quote;

    #[test]
    fn parses_every_construct() {
        let s: System = syn::parse2(quote! {
            /// docs
            #[runtime = ::nlcsg_runtime]
            pub system Demo {
                param depth = 3;
                root top;
                node top = if depth > 0 { calc { depth = depth - 1; } -> kids }
                           else if depth > -1 { box(-1, -1, -1, 1, 1, 1) }
                           else { sphere(1.0) };
                node kids = transform [translate(0, 1, 0), taper(y: 1 - 0.5 * y)] -> union {
                    top,
                    material { color: (1, 0, 0) } -> cylinder(0, 1, 0.1),
                };
            }
        })
        .unwrap();
        assert_eq!(s.name, "Demo");
        assert!(s.runtime.is_some());
        assert_eq!(s.items.len(), 4);
        match &s.items[3] {
            Item::Node {
                body: NodeExpr::Transform { ops, child, .. },
                ..
            } => {
                assert_eq!(ops.len(), 2);
                assert_eq!(ops[1].args[0].label.as_ref().unwrap(), "y");
                assert!(
                    matches!(**child, NodeExpr::Csg { ref children, .. } if children.len() == 2)
                );
            }
            _ => panic!("expected a transform"),
        }
        match &s.items[2] {
            Item::Node {
                body: NodeExpr::If { branches, .. },
                ..
            } => assert_eq!(branches.len(), 2),
            _ => panic!("expected an if"),
        }
    }

    #[test]
    fn syntax_errors_point_at_the_token() {
        let e = syn::parse2::<System>(quote! { system S { param d = 1 } })
            .err()
            .unwrap();
        assert!(e.to_string().contains("expected `;`"), "{e}");
        let e = syn::parse2::<System>(quote! { system S { nod x = y; } })
            .err()
            .unwrap();
        assert!(e.to_string().contains("expected one of"), "{e}");
    }
}
