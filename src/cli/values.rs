//! Parsers of command-line numbers with messages that say what was expected. The commands
//! allow negative numbers (`--threads -1` reaches these parsers instead of being taken for a
//! flag), so a negative count is refused here, by name.

use std::str::FromStr;

/// A whole number of `T` (an unsigned type): "-1" and "2.5" are refused in words.
pub fn whole<T: FromStr>(s: &str) -> Result<T, String> {
    let t = s.trim();
    if t.starts_with('-') {
        return Err(format!("expected a whole number, 0 or more; found {s}"));
    }
    t.parse()
        .map_err(|_| format!("expected a whole number, found '{s}'"))
}

/// A finite `f32`: NaN and infinities are refused.
pub fn finite_f32(s: &str) -> Result<f32, String> {
    let x: f32 = s
        .trim()
        .parse()
        .map_err(|_| format!("expected a number, found '{s}'"))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("expected a finite number, found {s}"))
    }
}

/// A finite `f64`: NaN and infinities are refused.
pub fn finite_f64(s: &str) -> Result<f64, String> {
    finite_f32(s)?;
    s.trim()
        .parse()
        .map_err(|_| format!("expected a number, found '{s}'"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negative_counts_and_non_finite_numbers_are_refused_in_words() {
        assert_eq!(whole::<usize>("3"), Ok(3));
        assert!(whole::<usize>("-1").unwrap_err().contains("0 or more"));
        assert!(whole::<u32>("2.5").unwrap_err().contains("whole number"));
        assert!(whole::<u32>("99999999999").is_err());
        assert_eq!(finite_f32("-1.5"), Ok(-1.5));
        assert!(finite_f32("nan").unwrap_err().contains("finite"));
        assert!(finite_f32("inf").unwrap_err().contains("finite"));
        assert!(finite_f64("NaN").is_err());
        assert_eq!(finite_f64("0.02"), Ok(0.02));
    }
}
