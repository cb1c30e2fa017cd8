//! Expressions over the model's parameters: the language's one expression type
//! (`nlcsg_lang::expr`), with the vocabulary's instance hash, as the runtime's modules name them.

pub use nlcsg_lang::expr::{Env, Expr, ParamId, ParamSet, Ty};
pub use nlcsg_lang::vocab::{child_instance, hash_value, mix64, BinOp, Func};
