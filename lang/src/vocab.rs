//! The vocabulary of the language, once: operators and functions with their arithmetic, the
//! primitives with their argument names and rules, axes, CSG operators, transforms, material
//! fields with their defaults, and the instance hash. The compiler checks against it and the
//! runtime evaluates with it, so the two cannot disagree.

/// A binary operator. Comparisons and logic give 1.0 for true and 0.0 for false.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
    And,
    Or,
}

/// 1.0 for true, 0.0 for false: booleans as numbers, in the runtime and inside derivatives.
#[inline]
pub fn truth(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

impl BinOp {
    pub fn is_comparison(self) -> bool {
        matches!(
            self,
            BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge | BinOp::Eq | BinOp::Ne
        )
    }

    pub fn is_logic(self) -> bool {
        matches!(self, BinOp::And | BinOp::Or)
    }

    /// The variant's name, as emitted code spells it.
    pub fn variant(self) -> &'static str {
        match self {
            BinOp::Add => "Add",
            BinOp::Sub => "Sub",
            BinOp::Mul => "Mul",
            BinOp::Div => "Div",
            BinOp::Lt => "Lt",
            BinOp::Le => "Le",
            BinOp::Gt => "Gt",
            BinOp::Ge => "Ge",
            BinOp::Eq => "Eq",
            BinOp::Ne => "Ne",
            BinOp::And => "And",
            BinOp::Or => "Or",
        }
    }

    /// The value of `x op y` (logic on "not 0"; evaluators short-circuit before calling this).
    #[inline]
    pub fn apply(self, x: f64, y: f64) -> f64 {
        match self {
            BinOp::Add => x + y,
            BinOp::Sub => x - y,
            BinOp::Mul => x * y,
            BinOp::Div => x / y,
            BinOp::Lt => truth(x < y),
            BinOp::Le => truth(x <= y),
            BinOp::Gt => truth(x > y),
            BinOp::Ge => truth(x >= y),
            BinOp::Eq => truth(x == y),
            BinOp::Ne => truth(x != y),
            BinOp::And => truth(x != 0.0 && y != 0.0),
            BinOp::Or => truth(x != 0.0 || y != 0.0),
        }
    }
}

/// A built-in function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Func {
    Sin,
    Cos,
    Tan,
    Sqrt,
    Pow,
    Exp,
    Ln,
    Abs,
    Min,
    Max,
    Floor,
    Clamp,
}

impl Func {
    pub const ALL: [Func; 12] = [
        Func::Sin,
        Func::Cos,
        Func::Tan,
        Func::Sqrt,
        Func::Pow,
        Func::Exp,
        Func::Ln,
        Func::Abs,
        Func::Min,
        Func::Max,
        Func::Floor,
        Func::Clamp,
    ];

    /// The name in the language.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Sqrt => "sqrt",
            Func::Pow => "pow",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Abs => "abs",
            Func::Min => "min",
            Func::Max => "max",
            Func::Floor => "floor",
            Func::Clamp => "clamp",
        }
    }

    /// The variant's name, as emitted code spells it.
    pub fn variant(self) -> &'static str {
        match self {
            Func::Sin => "Sin",
            Func::Cos => "Cos",
            Func::Tan => "Tan",
            Func::Sqrt => "Sqrt",
            Func::Pow => "Pow",
            Func::Exp => "Exp",
            Func::Ln => "Ln",
            Func::Abs => "Abs",
            Func::Min => "Min",
            Func::Max => "Max",
            Func::Floor => "Floor",
            Func::Clamp => "Clamp",
        }
    }

    pub fn from_name(s: &str) -> Option<Func> {
        Func::ALL.into_iter().find(|f| f.name() == s)
    }

    pub fn arity(self) -> usize {
        match self {
            Func::Pow | Func::Min | Func::Max => 2,
            Func::Clamp => 3,
            _ => 1,
        }
    }

    /// The function's value; `a` holds at least [`Func::arity`] arguments.
    #[inline]
    pub fn apply(self, a: &[f64]) -> f64 {
        match self {
            Func::Sin => a[0].sin(),
            Func::Cos => a[0].cos(),
            Func::Tan => a[0].tan(),
            Func::Sqrt => a[0].sqrt(),
            Func::Pow => a[0].powf(a[1]),
            Func::Exp => a[0].exp(),
            Func::Ln => a[0].ln(),
            Func::Abs => a[0].abs(),
            Func::Min => a[0].min(a[1]),
            Func::Max => a[0].max(a[1]),
            Func::Floor => a[0].floor(),
            // Not f64::clamp: that panics when lo > hi, and a user can write that.
            Func::Clamp => a[0].max(a[1]).min(a[2]),
        }
    }
}

/// The kinds of primitive, with the names and arguments the language uses. Cylinder, cone and
/// torus stand on the y axis, as POV-Ray's do.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Shape {
    /// `sphere(r)`, centred at the origin.
    Sphere,
    /// `box(x0, y0, z0, x1, y1, z1)`, the corners.
    Box,
    /// `cylinder(y0, y1, r)`: capped, along y.
    Cylinder,
    /// `cone(y0, r0, y1, r1)`: a truncated cone (frustum), capped, along y.
    Cone,
    /// `torus(major, minor)`: around the y axis, in the xz plane.
    Torus,
}

/// A broken argument rule: the argument to blame (if one is) and the message.
pub type ShapeViolation = (Option<usize>, String);

impl Shape {
    pub const ALL: [Shape; 5] = [
        Shape::Sphere,
        Shape::Box,
        Shape::Cylinder,
        Shape::Cone,
        Shape::Torus,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Shape::Sphere => "sphere",
            Shape::Box => "box",
            Shape::Cylinder => "cylinder",
            Shape::Cone => "cone",
            Shape::Torus => "torus",
        }
    }

    /// The variant's name, as emitted code spells it.
    pub fn variant(self) -> &'static str {
        match self {
            Shape::Sphere => "Sphere",
            Shape::Box => "Box",
            Shape::Cylinder => "Cylinder",
            Shape::Cone => "Cone",
            Shape::Torus => "Torus",
        }
    }

    pub fn from_name(s: &str) -> Option<Shape> {
        Shape::ALL.into_iter().find(|k| k.name() == s)
    }

    /// The names of the arguments, in order.
    pub fn arg_names(self) -> &'static [&'static str] {
        match self {
            Shape::Sphere => &["radius"],
            Shape::Box => &["x0", "y0", "z0", "x1", "y1", "z1"],
            Shape::Cylinder => &["y0", "y1", "radius"],
            Shape::Cone => &["y0", "r0", "y1", "r1"],
            Shape::Torus => &["major", "minor"],
        }
    }

    /// The argument rules, checked on the arguments that are known (`None`: not known yet, as
    /// for a parameter at compile time). The compiler calls this with what it can fold, the
    /// runtime with every value: one rule, two times of checking.
    pub fn violation(self, v: &[Option<f64>]) -> Option<ShapeViolation> {
        let names = self.arg_names();
        if v.len() != names.len() {
            return Some((
                None,
                format!(
                    "{} takes {} arguments ({}), got {}",
                    self.name(),
                    names.len(),
                    names.join(", "),
                    v.len()
                ),
            ));
        }
        for (i, x) in v.iter().enumerate() {
            if let Some(x) = x {
                if !x.is_finite() {
                    return Some((Some(i), format!("{} {} is {x}", self.name(), names[i])));
                }
            }
        }
        let n = crate::number::short;
        let positive = |i: usize| match v[i] {
            Some(x) if x <= 0.0 => Some((
                Some(i),
                format!("{} {} must be > 0, got {}", self.name(), names[i], n(x)),
            )),
            _ => None,
        };
        let ordered = |i: usize, j: usize| match (v[i], v[j]) {
            (Some(a), Some(b)) if a >= b => Some((
                Some(j),
                format!(
                    "{} needs {} < {}, got {} and {}",
                    self.name(),
                    names[i],
                    names[j],
                    n(a),
                    n(b)
                ),
            )),
            _ => None,
        };
        match self {
            Shape::Sphere => positive(0),
            Shape::Box => ordered(0, 3)
                .or_else(|| ordered(1, 4))
                .or_else(|| ordered(2, 5)),
            Shape::Cylinder => ordered(0, 1).or_else(|| positive(2)),
            Shape::Cone => ordered(0, 2).or_else(|| {
                for i in [1, 3] {
                    if let Some(r) = v[i] {
                        if r < 0.0 {
                            return Some((
                                Some(i),
                                format!("cone {} must be >= 0, got {}", names[i], n(r)),
                            ));
                        }
                    }
                }
                (v[1] == Some(0.0) && v[3] == Some(0.0))
                    .then(|| (None, "cone needs r0 > 0 or r1 > 0, not both 0".to_string()))
            }),
            Shape::Torus => positive(0)
                .or_else(|| positive(1))
                .or_else(|| match (v[0], v[1]) {
                    (Some(major), Some(minor)) if minor >= major => Some((
                        Some(1),
                        format!(
                            "torus needs minor < major (a ring torus), got major = {} and minor = {}",
                            n(major),
                            n(minor)
                        ),
                    )),
                    _ => None,
                }),
        }
    }
}

/// A coordinate axis: of a nonlinear transform, or of `rotate(x: …)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

    pub fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        }
    }

    pub fn variant(self) -> &'static str {
        match self {
            Axis::X => "X",
            Axis::Y => "Y",
            Axis::Z => "Z",
        }
    }

    pub fn from_name(s: &str) -> Option<Axis> {
        Axis::ALL.into_iter().find(|a| a.name() == s)
    }

    /// The unit vector along the axis.
    pub fn unit(self) -> [f64; 3] {
        match self {
            Axis::X => [1.0, 0.0, 0.0],
            Axis::Y => [0.0, 1.0, 0.0],
            Axis::Z => [0.0, 0.0, 1.0],
        }
    }
}

/// A CSG operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CsgOp {
    Union,
    Intersection,
    /// The first child minus all the others.
    Difference,
}

impl CsgOp {
    pub const ALL: [CsgOp; 3] = [CsgOp::Union, CsgOp::Intersection, CsgOp::Difference];

    pub fn name(self) -> &'static str {
        match self {
            CsgOp::Union => "union",
            CsgOp::Intersection => "intersection",
            CsgOp::Difference => "difference",
        }
    }

    pub fn variant(self) -> &'static str {
        match self {
            CsgOp::Union => "Union",
            CsgOp::Intersection => "Intersection",
            CsgOp::Difference => "Difference",
        }
    }

    pub fn from_name(s: &str) -> Option<CsgOp> {
        CsgOp::ALL.into_iter().find(|o| o.name() == s)
    }
}

/// The transforms of a T-node's list, by name.
pub const TRANSFORMS: [&str; 6] = ["translate", "scale", "rotate", "taper", "twist", "bend"];

/// The transforms written `name(axis: profile)`, the profile an expression in the axis's
/// coordinate: Barr's taper and twist. The front end reads them alike, and the optimizer
/// differentiates their profiles (`TOp::profile_mut`).
pub const PROFILE_TRANSFORMS: [&str; 2] = ["taper", "twist"];

/// A material's Phong finish (POV-Ray's names), as written.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Finish {
    pub ambient: f64,
    pub diffuse: f64,
    pub specular: f64,
    pub shininess: f64,
    /// Mirror reflection weight in [0, 1].
    pub reflection: f64,
}

impl Finish {
    /// What a material does not say.
    pub const DEFAULT: Finish = Finish {
        ambient: 0.12,
        diffuse: 0.75,
        specular: 0.35,
        shininess: 40.0,
        reflection: 0.0,
    };

    /// The field names, in order; `color` is the material's other field.
    pub const FIELDS: [&'static str; 5] =
        ["ambient", "diffuse", "specular", "shininess", "reflection"];

    /// The fields in the order of [`Finish::FIELDS`].
    pub fn values(&self) -> [f64; 5] {
        [
            self.ambient,
            self.diffuse,
            self.specular,
            self.shininess,
            self.reflection,
        ]
    }

    /// The finish of field values in the order of [`Finish::FIELDS`].
    pub fn from_values(v: [f64; 5]) -> Finish {
        let [ambient, diffuse, specular, shininess, reflection] = v;
        Finish {
            ambient,
            diffuse,
            specular,
            shininess,
            reflection,
        }
    }

    /// The index of field `name` in [`Finish::FIELDS`].
    pub fn field_index(name: &str) -> Option<usize> {
        Finish::FIELDS.iter().position(|f| *f == name)
    }

    /// The largest value of each field, in the order of [`Finish::FIELDS`]: what shading can
    /// use and stay finite (a specular weight of 1e308 times a highlight of 0 is NaN, and
    /// shading is in f32). Far past any finish a picture needs.
    pub const MAX: [f64; 5] = [MAX_WEIGHT, MAX_WEIGHT, MAX_WEIGHT, 1e6, 1.0];

    /// What is wrong with field `index` at value `v`, if anything: every field is a finite
    /// number from 0 to its [`Finish::MAX`] (the reflection weight at most 1). The compiler
    /// asks this of constants, the runtime of values computed per instance.
    pub fn violation(index: usize, v: f64) -> Option<String> {
        let name = Finish::FIELDS[index];
        in_range(|| format!("`{name}`"), v, Finish::MAX[index])
    }
}

/// The largest colour channel and ambient, diffuse or specular weight a material may have.
pub const MAX_WEIGHT: f64 = 1e3;

/// What is wrong with a colour channel (`index` 0, 1, 2: red, green, blue) at value `v`, if
/// anything: a finite number from 0 to [`MAX_WEIGHT`] (linear RGB; above 1 brightens).
pub fn color_violation(index: usize, v: f64) -> Option<String> {
    let name = ["red", "green", "blue"][index];
    in_range(|| format!("the colour's {name}"), v, MAX_WEIGHT)
}

/// `what` at `v` outside 0 to `max`, said in words, or `None`. The words are made only for a
/// value outside: the runtime asks this of every material it evaluates, per ray.
fn in_range(what: impl FnOnce() -> String, v: f64, max: f64) -> Option<String> {
    if v.is_finite() && (0.0..=max).contains(&v) {
        return None;
    }
    let (what, v_) = (what(), crate::number::short(v));
    if !v.is_finite() {
        Some(format!("{what} is {v_}, not a finite number"))
    } else if v < 0.0 {
        Some(format!("{what} is {v_}; it must be ≥ 0"))
    } else if v > max {
        Some(format!("{what} is {v_}; it must be at most {max}"))
    } else {
        None
    }
}

impl Finish {
    /// The field named `name`.
    pub fn field_mut(&mut self, name: &str) -> Option<&mut f64> {
        match name {
            "ambient" => Some(&mut self.ambient),
            "diffuse" => Some(&mut self.diffuse),
            "specular" => Some(&mut self.specular),
            "shininess" => Some(&mut self.shininess),
            "reflection" => Some(&mut self.reflection),
            _ => None,
        }
    }
}

impl Default for Finish {
    fn default() -> Finish {
        Finish::DEFAULT
    }
}

/// The fewest children of a union that is traced through a hierarchy over them (its children's
/// boxes, per state), not child by child: a union written out wide (`union { a, b, … }` of
/// hundreds) is then tested a few boxes at a time, as a `repeat` is. The prepared graph builds
/// the hierarchy, and compiled code asks for it at unions this wide.
pub const WIDE_UNION: usize = 16;

/// The most instances one `repeat` makes (`repeat i in a..b` needs b − a ≤ this): more is
/// almost surely a mistake, and every instance is a bounds-cache state.
pub const MAX_REPEAT: usize = 4096;

/// Names that mean a constant in every expression (`pi`), and the conversions between the
/// units of angles: `rotate` takes degrees, twist and bend radians.
pub const CONSTANTS: [(&str, f64); 2] =
    [("pi", std::f64::consts::PI), ("tau", std::f64::consts::TAU)];

/// `radians(d)`: degrees to radians; `degrees(r)`: radians to degrees. Sugar for a product,
/// so they need no runtime function.
pub const CONVERSIONS: [(&str, f64); 2] = [
    ("radians", std::f64::consts::PI / 180.0),
    ("degrees", 180.0 / std::f64::consts::PI),
];

/// The most arguments `hash(…)` takes.
pub const MAX_HASH_ARGS: usize = 8;

/// The most parameters a model may declare (the bounds cache keys states on a 64-bit set, two
/// bits of which are the instance identity and the axis coordinate).
pub const MAX_PARAMS: usize = 62;

/// Mixes 64 bits well (SplitMix64's finalizer): used for instance identities and `hash`.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The instance identity of child `index` of a CSG node reached with identity `parent`.
#[inline]
pub fn child_instance(parent: u64, index: usize) -> u64 {
    mix64(parent ^ (index as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15))
}

/// The value of `hash(args)` at an instance: uniform in [0, 1).
pub fn hash_value(instance: u64, args: &[f64]) -> f64 {
    let mut h = mix64(instance ^ 0x5851_f42d_4c95_7f2d);
    for a in args {
        // +0.0 and -0.0 hash alike.
        let bits = if *a == 0.0 { 0 } else { a.to_bits() };
        h = mix64(h ^ bits);
    }
    (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for f in Func::ALL {
            assert_eq!(Func::from_name(f.name()), Some(f));
        }
        for s in Shape::ALL {
            assert_eq!(Shape::from_name(s.name()), Some(s));
        }
        for o in CsgOp::ALL {
            assert_eq!(CsgOp::from_name(o.name()), Some(o));
        }
        for a in Axis::ALL {
            assert_eq!(Axis::from_name(a.name()), Some(a));
        }
    }

    #[test]
    fn shape_rules_blame_the_argument() {
        assert_eq!(Shape::Sphere.violation(&[Some(1.0)]), None);
        assert_eq!(Shape::Sphere.violation(&[Some(-1.0)]).unwrap().0, Some(0));
        assert_eq!(Shape::Sphere.violation(&[None]), None);
        let bad_box = [Some(0.0), Some(0.0), Some(0.0), Some(1.0), Some(-1.0), None];
        assert_eq!(Shape::Box.violation(&bad_box).unwrap().0, Some(4));
        assert!(Shape::Torus
            .violation(&[Some(1.0), Some(2.0)])
            .unwrap()
            .1
            .contains("minor < major"));
        assert!(Shape::Cone
            .violation(&[Some(0.0), Some(0.0), Some(1.0), Some(0.0)])
            .is_some());
        assert!(Shape::Sphere.violation(&[Some(f64::NAN)]).is_some());
        assert!(Shape::Sphere.violation(&[]).is_some());
    }
}
