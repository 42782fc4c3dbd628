//! Number and text encodings of the report: four significant digits for
//! tables and for the plotted data, JSON that cannot end its `<script>`
//! element, and HTML-escaped text.

/// Four significant digits, as the `auvtrack run` table prints them: plain
/// between 0.01 and 1e5 (trailing zeros kept, so every cell shows four
/// digits), scientific outside; `—` for a non-finite value.
pub fn significant(x: f64) -> String {
    let a = x.abs();
    if !x.is_finite() {
        "—".into()
    } else if a == 0.0 {
        "0".into()
    } else if (1e-2..1e5).contains(&a) {
        // The exponent after rounding to four digits (9.9996 → 10.00).
        let rounded: f64 = format!("{x:.3e}").parse().unwrap_or(x);
        let digits = (3 - rounded.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

/// The shortest JSON number with four significant digits of `x` (the
/// plotted data: a screen shows far less), or `null` when not finite.
pub(crate) fn compact(x: f64, out: &mut String) {
    if !x.is_finite() {
        out.push_str("null");
        return;
    }
    if x == 0.0 {
        out.push('0');
        return;
    }
    let sci = format!("{x:.3e}");
    let (mantissa, exponent) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    let mantissa = trim_zeros(mantissa);
    // Plain notation when it is not longer: 0.001234 … 123400.
    if (-3..=5).contains(&exponent) {
        let digits = (3 - exponent).max(0) as usize;
        let rounded: f64 = sci.parse().unwrap_or(x);
        let plain = format!("{rounded:.digits$}");
        let plain = if plain.contains('.') {
            trim_zeros(&plain)
        } else {
            &plain
        };
        out.push_str(plain);
    } else {
        out.push_str(mantissa);
        out.push('e');
        out.push_str(&exponent.to_string());
    }
}

fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// `text` escaped for HTML element content and quoted attribute values.
pub(crate) fn html(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// JSON text made safe inside a `<script type="application/json">`
/// element: `<`, `>` and `&` (which can only occur inside JSON strings)
/// become `\u003c`, `\u003e`, `\u0026`, so no `</script>` or `<!--` can
/// appear; JSON.parse restores them.
pub(crate) fn script_safe(json: &str) -> String {
    let mut out = String::with_capacity(json.len());
    for c in json.chars() {
        match c {
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            '\u{2028}' => out.push_str("\\u2028"),
            '\u{2029}' => out.push_str("\\u2029"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(x: f64) -> String {
        let mut s = String::new();
        compact(x, &mut s);
        s
    }

    #[test]
    fn four_significant_digits_in_tables() {
        assert_eq!(significant(0.7957781), "0.7958");
        assert_eq!(significant(25934.04), "25934");
        assert_eq!(significant(682.521), "682.5");
        assert_eq!(significant(0.000240235), "2.402e-4");
        assert_eq!(significant(-1.04), "-1.040");
        assert_eq!(significant(9.99996), "10.00");
        assert_eq!(significant(f64::NAN), "—");
        assert_eq!(significant(0.0), "0");
    }

    #[test]
    fn compact_numbers_keep_four_digits_and_parse_back() {
        assert_eq!(c(0.7957781), "0.7958");
        assert_eq!(c(25934.04), "25930");
        assert_eq!(c(0.000240235), "2.402e-4");
        assert_eq!(c(-1.04), "-1.04");
        assert_eq!(c(1.0), "1");
        assert_eq!(c(150.0), "150");
        assert_eq!(c(1.5e12), "1.5e12");
        assert_eq!(c(f64::INFINITY), "null");
        for x in [1.234567e-9, -98765.4321, 2.71, 0.00999999, 1e300] {
            let back: f64 = c(x).parse().unwrap();
            assert!(((back - x) / x).abs() <= 5e-4, "{x} → {} → {back}", c(x));
        }
    }

    #[test]
    fn script_safe_json_cannot_close_the_element() {
        let json = serde_json::to_string("</script><script>alert(1)</script>&<!--").unwrap();
        let safe = script_safe(&json);
        assert!(!safe.contains('<') && !safe.contains('>') && !safe.contains('&'));
        let back: String = serde_json::from_str(&safe).unwrap();
        assert_eq!(back, "</script><script>alert(1)</script>&<!--");
    }

    #[test]
    fn html_escapes_markup() {
        assert_eq!(
            html("<img src=x onerror=\"a('b')\">&"),
            "&lt;img src=x onerror=&quot;a(&#39;b&#39;)&quot;&gt;&amp;"
        );
    }
}
