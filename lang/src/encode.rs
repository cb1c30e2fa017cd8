//! The IR as a compact text, for the compiler to embed in the code it emits: a model of 2000
//! nodes quoted as Rust data (nested `Vec`s and struct literals in one function) took rustc a
//! minute and a gigabyte to optimize; as one string literal, decoded when the model is built,
//! it costs nothing to compile. Exact: numbers are written as their bits. The decoder needs no
//! parser crate, so the runtime reads it without the front end (feature `decode` alone), and
//! the macro, which only writes it, builds without the decoder.
//!
//! Tokens are separated by one space; a string is `<byte length>:<bytes>`.

use crate::ir::*;
use crate::vocab::BinOp;

const OPS: [BinOp; 12] = [
    BinOp::Add,
    BinOp::Sub,
    BinOp::Mul,
    BinOp::Div,
    BinOp::Lt,
    BinOp::Le,
    BinOp::Gt,
    BinOp::Ge,
    BinOp::Eq,
    BinOp::Ne,
    BinOp::And,
    BinOp::Or,
];

fn index_of<T: PartialEq>(all: &[T], x: &T) -> usize {
    all.iter()
        .position(|a| a == x)
        .expect("every variant is listed")
}

struct Writer(String);

impl Writer {
    fn tok(&mut self, t: &str) {
        self.0.push_str(t);
        self.0.push(' ');
    }
    fn num(&mut self, n: usize) {
        self.tok(&n.to_string());
    }
    fn f64(&mut self, v: f64) {
        self.tok(&format!("{:x}", v.to_bits()));
    }
    fn str(&mut self, s: &str) {
        self.0.push_str(&format!("{}:{s} ", s.len()));
    }
    fn expr(&mut self, e: &Expr) {
        match e {
            Expr::Num(v) => {
                self.tok("n");
                self.f64(*v);
            }
            Expr::Bool(b) => self.tok(if *b { "t" } else { "f" }),
            Expr::Param(i) => {
                self.tok("p");
                self.num(i.index());
            }
            Expr::Coord => self.tok("c"),
            Expr::Neg(a) => {
                self.tok("-");
                self.expr(a);
            }
            Expr::Not(a) => {
                self.tok("!");
                self.expr(a);
            }
            Expr::Bin(op, a, b) => {
                self.tok("o");
                self.num(index_of(&OPS, op));
                self.expr(a);
                self.expr(b);
            }
            Expr::Call(f, args) => {
                self.tok("F");
                self.num(index_of(&Func::ALL, f));
                self.exprs(args);
            }
            Expr::Hash(args) => {
                self.tok("h");
                self.exprs(args);
            }
        }
    }
    fn exprs<'a>(&mut self, es: impl IntoIterator<Item = &'a Expr>) {
        let es: Vec<&Expr> = es.into_iter().collect();
        self.num(es.len());
        for e in es {
            self.expr(e);
        }
    }
    fn axis(&mut self, a: &Axis) {
        self.num(index_of(&Axis::ALL, a));
    }
    /// A transform as its parts: its name, its axis (`-` for none) and its expressions; a
    /// fused matrix as its twelve numbers.
    fn op(&mut self, o: &TOp) {
        self.tok(o.name());
        if let TOp::Matrix(m) = o {
            m.iter().for_each(|v| self.f64(*v));
            return;
        }
        match o.axis() {
            Some(a) => self.axis(&a),
            None => self.tok("-"),
        }
        self.exprs(o.exprs());
    }
    fn kind(&mut self, k: &NodeKind) {
        match k {
            NodeKind::Primitive { shape, args } => {
                self.tok("prim");
                self.num(index_of(&Shape::ALL, shape));
                self.exprs(args);
            }
            NodeKind::Csg { op, children } => {
                self.tok("csg");
                self.num(index_of(&Csg::ALL, op));
                self.num(children.len());
                children.iter().for_each(|c| self.num(c.index()));
            }
            NodeKind::Transform { ops, child } => {
                self.tok("tf");
                self.num(ops.len());
                ops.iter().for_each(|o| self.op(o));
                self.num(child.index());
            }
            NodeKind::Calc { assign, child } => {
                self.tok("calc");
                self.num(assign.len());
                for (p, e) in assign {
                    self.num(p.index());
                    self.expr(e);
                }
                self.num(child.index());
            }
            NodeKind::Select {
                branches,
                otherwise,
            } => {
                self.tok("sel");
                self.num(branches.len());
                for (c, n) in branches {
                    self.expr(c);
                    self.num(n.index());
                }
                self.num(otherwise.index());
            }
            NodeKind::Material { spec, child } => {
                self.tok("mat");
                self.exprs(spec.exprs());
                self.num(child.index());
            }
            NodeKind::Fail { message } => {
                self.tok("fail");
                self.str(message);
            }
        }
    }
}

/// `m` as text (see the module's documentation); [`decode`] gives it back, exactly.
pub fn encode(m: &Graph) -> String {
    let mut w = Writer(String::new());
    w.str(&m.name);
    w.num(m.params.len());
    for p in &m.params {
        w.str(&p.name);
        w.f64(p.default);
        w.tok(if p.local { "t" } else { "f" });
        match p.range {
            None => w.tok("f"),
            Some([lo, hi]) => {
                w.tok("t");
                w.f64(lo);
                w.f64(hi);
            }
        }
    }
    w.num(m.nodes.len());
    for n in &m.nodes {
        w.str(&n.name);
        w.tok(if n.anonymous { "t" } else { "f" });
        w.tok(match n.role {
            Role::Plain => "f",
            Role::Repeat => "t",
            Role::Detail => "d",
        });
        w.kind(&n.kind);
    }
    w.num(m.root.index());
    w.0
}

#[cfg(feature = "decode")]
struct Reader<'a> {
    s: &'a str,
}

#[cfg(feature = "decode")]
type R<T> = Result<T, String>;

#[cfg(feature = "decode")]
impl<'a> Reader<'a> {
    fn tok(&mut self) -> R<&'a str> {
        let (t, rest) = self
            .s
            .split_once(' ')
            .ok_or_else(|| "the text ends early".to_string())?;
        self.s = rest;
        Ok(t)
    }
    fn num(&mut self) -> R<usize> {
        let t = self.tok()?;
        t.parse().map_err(|_| format!("`{t}` is not a count"))
    }
    fn node(&mut self) -> R<NodeId> {
        let i = self.num()?;
        u32::try_from(i)
            .map(NodeId)
            .map_err(|_| format!("{i} is not a node's index"))
    }
    fn f64(&mut self) -> R<f64> {
        let t = self.tok()?;
        u64::from_str_radix(t, 16)
            .map(f64::from_bits)
            .map_err(|_| format!("`{t}` is not a number's bits"))
    }
    fn role(&mut self) -> R<Role> {
        match self.tok()? {
            "f" => Ok(Role::Plain),
            "t" => Ok(Role::Repeat),
            "d" => Ok(Role::Detail),
            t => Err(format!("`{t}` is not a node's role (f, t or d)")),
        }
    }
    fn bool(&mut self) -> R<bool> {
        match self.tok()? {
            "t" => Ok(true),
            "f" => Ok(false),
            t => Err(format!("`{t}` is not t or f")),
        }
    }
    fn str(&mut self) -> R<String> {
        let (len, rest) = self
            .s
            .split_once(':')
            .ok_or_else(|| "a string has no length".to_string())?;
        let len: usize = len.parse().map_err(|_| format!("bad length `{len}`"))?;
        let text = rest.get(..len).ok_or("a string runs past the end")?;
        self.s = rest
            .get(len..)
            .and_then(|r| r.strip_prefix(' '))
            .ok_or("a string is not followed by a space")?;
        Ok(text.to_string())
    }
    fn pick<T: Copy>(&mut self, all: &[T]) -> R<T> {
        let i = self.num()?;
        all.get(i).copied().ok_or_else(|| format!("no variant {i}"))
    }
    fn expr(&mut self) -> R<Expr> {
        Ok(match self.tok()? {
            "n" => Expr::Num(self.f64()?),
            "t" => Expr::Bool(true),
            "f" => Expr::Bool(false),
            "p" => Expr::Param(ParamId::new(self.num()?)),
            "c" => Expr::Coord,
            "-" => Expr::Neg(Box::new(self.expr()?)),
            "!" => Expr::Not(Box::new(self.expr()?)),
            "o" => {
                let op = self.pick(&OPS)?;
                let a = self.expr()?;
                Expr::bin(op, a, self.expr()?)
            }
            "F" => {
                let f = self.pick(&Func::ALL)?;
                Expr::Call(f, self.exprs()?.into())
            }
            "h" => Expr::Hash(self.exprs()?.into()),
            t => return Err(format!("`{t}` is not an expression")),
        })
    }
    fn exprs(&mut self) -> R<Vec<Expr>> {
        let n = self.num()?;
        (0..n).map(|_| self.expr()).collect()
    }
    fn fixed<const N: usize>(&mut self) -> R<[Expr; N]> {
        let v = self.exprs()?;
        let n = v.len();
        v.try_into()
            .map_err(|_| format!("{n} expressions where {N} belong"))
    }
    fn op(&mut self) -> R<TOp> {
        let name = self.tok()?;
        if name == "matrix" {
            let mut m = [0.0; 12];
            for v in &mut m {
                *v = self.f64()?;
            }
            return Ok(TOp::Matrix(m));
        }
        let axis = match self.s.strip_prefix("- ") {
            Some(rest) => {
                self.s = rest;
                None
            }
            None => Some(self.pick(&Axis::ALL)?),
        };
        let exprs = self.exprs()?;
        let n = exprs.len();
        TOp::from_parts(name, axis, exprs).ok_or_else(|| {
            format!("`{name}` with axis {axis:?} and {n} expressions is not a transform")
        })
    }
    fn kind(&mut self) -> R<NodeKind> {
        Ok(match self.tok()? {
            "prim" => {
                let shape = self.pick(&Shape::ALL)?;
                NodeKind::Primitive {
                    shape,
                    args: self.exprs()?,
                }
            }
            "csg" => {
                let op = self.pick(&Csg::ALL)?;
                let n = self.num()?;
                NodeKind::Csg {
                    op,
                    children: (0..n).map(|_| self.node()).collect::<R<_>>()?,
                }
            }
            "tf" => {
                let n = self.num()?;
                let ops = (0..n).map(|_| self.op()).collect::<R<_>>()?;
                NodeKind::Transform {
                    ops,
                    child: self.node()?,
                }
            }
            "calc" => {
                let n = self.num()?;
                let assign = (0..n)
                    .map(|_| Ok((ParamId::new(self.num()?), self.expr()?)))
                    .collect::<R<_>>()?;
                NodeKind::Calc {
                    assign,
                    child: self.node()?,
                }
            }
            "sel" => {
                let n = self.num()?;
                let branches = (0..n)
                    .map(|_| Ok((self.expr()?, self.node()?)))
                    .collect::<R<_>>()?;
                NodeKind::Select {
                    branches,
                    otherwise: self.node()?,
                }
            }
            "mat" => {
                let [r, g, b, a, d, s, sh, rf] = self.fixed()?;
                NodeKind::Material {
                    spec: Box::new(MaterialSpec {
                        color: [r, g, b],
                        finish: [a, d, s, sh, rf],
                    }),
                    child: self.node()?,
                }
            }
            "fail" => NodeKind::Fail {
                message: self.str()?,
            },
            t => return Err(format!("`{t}` is not a node kind")),
        })
    }
}

/// The model [`encode`] wrote (with the `decode` feature); `Err` says what is wrong with a
/// text it did not write.
#[cfg(feature = "decode")]
pub fn decode(text: &str) -> Result<Graph, String> {
    let mut r = Reader { s: text };
    let name = r.str()?;
    let n = r.num()?;
    let params = (0..n)
        .map(|_| {
            Ok(Param {
                name: r.str()?,
                default: r.f64()?,
                local: r.bool()?,
                range: if r.bool()? {
                    Some([r.f64()?, r.f64()?])
                } else {
                    None
                },
            })
        })
        .collect::<R<_>>()?;
    let n = r.num()?;
    let nodes = (0..n)
        .map(|_| {
            Ok(Node {
                name: r.str()?,
                anonymous: r.bool()?,
                role: r.role()?,
                kind: r.kind()?,
            })
        })
        .collect::<R<_>>()?;
    let root = r.node()?;
    if !r.s.is_empty() {
        return Err("text after the model".into());
    }
    Ok(Graph {
        name,
        params,
        nodes,
        root,
    })
}
