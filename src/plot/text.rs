//! SVG text helpers: pixel coordinates printed compactly, XML escaping, and the estimated
//! width of a label in the chart font.

use super::FONT_PX;
use std::fmt::{self, Write as _};

/// Rough advance of one character of a sans-serif font, used to size margins and the legend.
const CHAR_PX: f64 = 0.6 * FONT_PX;

/// Estimated width of `s` in the chart font, px.
pub(super) fn text_px(s: &str) -> f64 {
    s.chars().count() as f64 * CHAR_PX
}

/// A pixel coordinate printed to 0.1 px without a trailing `.0`.
pub(super) struct Px(pub(super) f64);

impl fmt::Display for Px {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let tenths = (self.0 * 10.0).round();
        if tenths == 0.0 || !tenths.is_finite() {
            f.write_str("0")
        } else if tenths % 10.0 == 0.0 {
            write!(f, "{}", tenths / 10.0)
        } else {
            write!(f, "{:.1}", tenths / 10.0)
        }
    }
}

/// Text escaped for XML content and attribute values; characters XML 1.0 forbids are dropped.
pub(super) struct Esc<'a>(pub(super) &'a str);

impl fmt::Display for Esc<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for c in self.0.chars() {
            match c {
                '&' => f.write_str("&amp;")?,
                '<' => f.write_str("&lt;")?,
                '>' => f.write_str("&gt;")?,
                '"' => f.write_str("&quot;")?,
                '\'' => f.write_str("&apos;")?,
                '\t' | '\n' | '\r' => f.write_char(c)?,
                c if c < ' ' || c == '\u{FFFE}' || c == '\u{FFFF}' => {}
                c => f.write_char(c)?,
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixels_print_compactly() {
        assert_eq!(Px(12.0).to_string(), "12");
        assert_eq!(Px(12.34).to_string(), "12.3");
        assert_eq!(Px(-0.01).to_string(), "0");
        assert_eq!(Esc("a<b & 'c'").to_string(), "a&lt;b &amp; &apos;c&apos;");
        assert_eq!(Esc("bell\u{7}").to_string(), "bell");
    }
}
