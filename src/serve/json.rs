//! The little JSON the server writes: strings escaped, numbers finite (else `null`), objects
//! from fields already written. All of it ASCII (anything else escaped as `\uXXXX`), so that
//! it may ride in a header (`x-nlcsg-stats`), which takes no other.

/// `s` as a JSON string.
pub fn string(s: &str) -> String {
    let mut o = String::with_capacity(s.len() + 2);
    o.push('"');
    for c in s.chars() {
        match c {
            '"' => o += "\\\"",
            '\\' => o += "\\\\",
            '\n' => o += "\\n",
            c if (c as u32) < 0x20 || (c as u32) >= 0x7f => {
                for unit in c.encode_utf16(&mut [0; 2]) {
                    o += &format!("\\u{unit:04x}");
                }
            }
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// `x` as a JSON number; JSON has no infinity nor NaN, so those are `null`.
pub fn number(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        "null".into()
    }
}

/// An object of `fields`, each value already JSON.
pub fn object(fields: &[(&str, String)]) -> String {
    let body: Vec<String> = fields
        .iter()
        .map(|(k, v)| format!("{}:{v}", string(k)))
        .collect();
    format!("{{{}}}", body.join(","))
}

/// An array of values already JSON.
pub fn array(items: &[String]) -> String {
    format!("[{}]", items.join(","))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_and_non_finite_numbers() {
        assert_eq!(string("a\"b\\c\nd\u{1}"), r#""a\"b\\c\nd\u0001""#);
        // Only ASCII: a header carries it.
        assert_eq!(string("… é 😀"), r#""\u2026 \u00e9 \ud83d\ude00""#);
        assert_eq!(number(0.5), "0.5");
        assert_eq!(number(f64::NAN), "null");
        assert_eq!(
            object(&[("a", number(1.0)), ("b", array(&[string("x")]))]),
            r#"{"a":1,"b":["x"]}"#
        );
    }
}
