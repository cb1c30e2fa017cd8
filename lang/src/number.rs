//! How a number a user gave is written back in a message: as written for ordinary
//! magnitudes and whole numbers f64 counts exactly, in exponent form for huge or tiny ones
//! (`1e308`, not 309 digits).

/// `v` for a message.
pub fn short(v: f64) -> String {
    let whole = v.fract() == 0.0 && v.abs() <= 2f64.powi(53);
    if v != 0.0 && v.is_finite() && !whole && (v.abs() >= 1e6 || v.abs() < 1e-4) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn huge_and_tiny_numbers_in_exponent_form() {
        assert_eq!(super::short(1e308), "1e308");
        assert_eq!(super::short(-2.5e-9), "-2.5e-9");
        assert_eq!(super::short(0.25), "0.25");
        assert_eq!(super::short(0.0), "0");
        assert_eq!(super::short(f64::INFINITY), "inf");
        assert_eq!(super::short(123456.0), "123456");
        assert_eq!(super::short(9007199254740992.0), "9007199254740992");
        assert_eq!(super::short(9007199254740994.0), "9.007199254740994e15");
        assert_eq!(super::short(1234567.5), "1.2345675e6");
    }
}
