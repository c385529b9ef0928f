//! The one number formatter for text meant to be read (tables, reports, fit
//! summaries): fixed decimals inside a range of magnitudes, exponent form outside it.
//! Each output keeps its own [`NumberStyle`]; [`count`] writes "1 sample", "2 samples".

/// How numbers are written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NumberStyle {
    /// Decimals in fixed form.
    pub decimals: usize,
    /// Decimals of the mantissa in exponent form.
    pub exponent_decimals: usize,
    /// Magnitudes in `[low, high)` are written in fixed form.
    pub low: f64,
    /// See `low`.
    pub high: f64,
    /// How zero is written (`None`: in fixed form).
    pub zero: Option<&'static str>,
    /// How NaN and infinities are written (`None`: as Rust writes them).
    pub undefined: Option<&'static str>,
}

impl NumberStyle {
    /// `v` in this style.
    pub fn format(&self, v: f64) -> String {
        match (self.undefined, self.zero) {
            (Some(text), _) if !v.is_finite() => text.to_string(),
            (_, Some(text)) if v == 0.0 => text.to_string(),
            _ if v == 0.0 || (self.low..self.high).contains(&v.abs()) => {
                format!("{v:.*}", self.decimals)
            }
            _ => format!("{v:.*e}", self.exponent_decimals),
        }
    }
}

/// `n` things, in words: `1 sample`, `3 samples` (the plural adds `s`).
pub fn count(n: u64, thing: &str) -> String {
    if n == 1 {
        format!("1 {thing}")
    } else {
        format!("{n} {thing}s")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_agree_in_number() {
        assert_eq!(count(1, "thread"), "1 thread");
        assert_eq!(count(0, "point"), "0 points");
        assert_eq!(count(2, "array task"), "2 array tasks");
    }

    #[test]
    fn fixed_inside_the_range_exponent_outside() {
        let style = NumberStyle {
            decimals: 2,
            exponent_decimals: 1,
            low: 0.1,
            high: 10.0,
            zero: Some("zero"),
            undefined: Some("n/a"),
        };
        assert_eq!(style.format(0.25), "0.25");
        assert_eq!(style.format(-0.05), "-5.0e-2");
        assert_eq!(style.format(12.0), "1.2e1");
        assert_eq!(style.format(0.0), "zero");
        assert_eq!(style.format(f64::NAN), "n/a");
        let plain = NumberStyle {
            zero: None,
            undefined: None,
            ..style
        };
        assert_eq!(plain.format(0.0), "0.00");
        assert_eq!(plain.format(f64::INFINITY), "inf");
    }
}
