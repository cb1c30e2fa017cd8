//! `pl_system!`: the compiler of nlcsg. A model written as a CSG-pL-system becomes two things:
//! its optimized graph as data (for the interpreter) and a specialized renderer (compiled
//! code), both over the same runtime. See the README for the language.
//!
//! This entry point is a shim; each stage is a file named for what it does:
//! [`parse`] → [`lower`] (names, types) → [`check`] (cross-cutting rules) → [`optimize`]
//! (with [`derivative`]) → [`emit_graph`] and [`emit_code`].

mod emit_code;
mod emit_graph;
mod file;

use nlcsg_lang::front::{self, Front};
use nlcsg_lang::ir;
use proc_macro2::TokenStream;

/// Compiles a nonlinear CSG-pL-system, written inline or in a model file:
/// `pl_system!(file = "models/palm.nlcsg")` (relative to the crate's `Cargo.toml`; add
/// `, runtime = path` where the runtime is not `::nlcsg::runtime`). See the crate `nlcsg` for
/// the language and examples.
#[proc_macro]
pub fn pl_system(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    let input: TokenStream = input.into();
    match file::FileArgs::parse(&input) {
        Some(args) => file::generate(args).into(),
        None => generate(input).into(),
    }
}

/// The whole compiler on token streams, so tests can call it.
fn generate(input: TokenStream) -> TokenStream {
    match front::compile_all(input) {
        Ok(systems) => systems.iter().map(emit).collect(),
        Err(e) => e.to_compile_error(),
    }
}

fn emit(front: &Front) -> TokenStream {
    use quote::{format_ident, quote};
    let sys = &front.system;
    let rt = match &sys.runtime {
        Some(p) => quote!(#p),
        None => quote!(::nlcsg::runtime),
    };
    let m = &front.optimized;
    let name = &sys.name;
    let model_ty = format_ident!("{}Model", name);
    let vis = &sys.vis;
    let attrs = &sys.attrs;
    let snake = ir::snake_case(&name.to_string());
    let params: Vec<proc_macro2::Ident> = m
        .params
        .iter()
        .enumerate()
        .map(emit_code::param_field)
        .collect();
    // Local parameters are private fields with no setter.
    let field_vis: Vec<TokenStream> = m
        .params
        .iter()
        .map(|p| if p.local { quote!() } else { quote!(pub) })
        .collect();
    let public = |v: &[proc_macro2::Ident]| -> Vec<proc_macro2::Ident> {
        v.iter()
            .zip(&m.params)
            .filter(|(_, p)| !p.local)
            .map(|(i, _)| i.clone())
            .collect()
    };
    let setters = public(&params);
    let defaults: Vec<TokenStream> = m
        .params
        .iter()
        .map(|p| emit_graph::f64_lit(p.default))
        .collect();
    let indices: Vec<usize> = (0..params.len()).collect();
    let setter_docs: Vec<String> = m
        .params
        .iter()
        .filter(|p| !p.local)
        .map(|p| format!(" Sets `{}` (default {}).", p.name, p.default))
        .collect();
    let lang = quote!(#rt::__private::lang);
    // The IR as one string, decoded when the model is built: as Rust data it cost rustc a
    // minute and a gigabyte on a 1000-way union.
    let graph = nlcsg_lang::encode::encode(m);
    let unopt_graph = nlcsg_lang::encode::encode(&front.unoptimized);
    let scene = match &front.scene {
        Some(s) => {
            let s = emit_graph::scene(s, &lang);
            quote!(::core::option::Option::Some(#s))
        }
        None => quote!(::core::option::Option::None),
    };
    let code = emit_code::code(
        m,
        &rt,
        &emit_code::Names {
            params: name.clone(),
            model: model_ty.clone(),
        },
    );
    let warnings = front
        .warnings
        .iter()
        .enumerate()
        .map(|(i, (span, message))| {
            let w = format_ident!("unreachable_node_{}", i);
            // The use carries the node's span, so the warning points at the node.
            let used = proc_macro2::Ident::new(&w.to_string(), *span);
            quote! {
                const _: () = {
                    #[deprecated(note = #message)]
                    #[allow(non_upper_case_globals)]
                    const #w: () = ();
                    #used
                };
            }
        });
    let model_name = model_ty.to_string();
    let model_doc = format!(" The specialized renderer of [`{name}`], compiled by `pl_system!`.");
    let n_fixed = m
        .nodes
        .iter()
        .filter(|n| n.kind.is_fixed_transform())
        .count();
    quote! {
        #(#attrs)*
        #[derive(Clone, Copy, Debug, PartialEq)]
        #vis struct #name {
            #(#field_vis #params: f64,)*
        }

        impl ::core::default::Default for #name {
            fn default() -> Self {
                #name { #(#params: #defaults,)* }
            }
        }

        impl #name {
            /// The parameters at their defaults.
            pub fn new() -> Self {
                <Self as ::core::default::Default>::default()
            }

            #(
                #[doc = #setter_docs]
                pub fn #setters(mut self, value: f64) -> Self {
                    self.#setters = value;
                    self
                }
            )*

            /// Checks the model at these parameter values and builds its specialized renderer.
            pub fn build(self) -> #rt::__private::Result<#model_ty> {
                #model_ty::new(self, #rt::__private::Options::default())
            }

            /// As [`Self::build`], with other preparation options (refinement, caps).
            pub fn build_with(self, options: #rt::__private::Options) -> #rt::__private::Result<#model_ty> {
                #model_ty::new(self, options)
            }
        }

        impl #rt::__private::System for #name {
            type Compiled = #model_ty;
            const NAME: &'static str = #snake;

            fn graph() -> #rt::__private::Graph {
                #lang::encode::decode(#graph).expect("the IR as pl_system! encoded it")
            }

            fn unoptimized_graph() -> #rt::__private::Graph {
                #lang::encode::decode(#unopt_graph).expect("the IR as pl_system! encoded it")
            }

            fn scene_block() -> ::core::option::Option<#rt::__private::lang::ir::Scene> {
                #scene
            }

            fn values(&self) -> ::std::vec::Vec<f64> {
                ::std::vec::Vec::from([#(self.#params),*])
            }

            fn from_values(values: &[f64]) -> Self {
                #name { #(#params: values.get(#indices).copied().unwrap_or(#defaults),)* }
            }

            fn build_with(self, options: #rt::__private::Options) -> #rt::__private::Result<#model_ty> {
                #model_ty::new(self, options)
            }
        }

        #[doc = #model_doc]
        #vis struct #model_ty {
            p: #name,
            pre: #rt::__private::Prepared,
            maps: [#rt::__private::DAffine3; #n_fixed],
        }

        impl ::core::fmt::Debug for #model_ty {
            fn fmt(&self, f: &mut ::core::fmt::Formatter<'_>) -> ::core::fmt::Result {
                f.debug_struct(#model_name).field("params", &self.p).finish_non_exhaustive()
            }
        }

        #code

        #(#warnings)*
    }
}

#[cfg(test)]
mod snapshot;
