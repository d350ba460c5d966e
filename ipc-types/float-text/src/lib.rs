//! An `f64` in the text that `format!("{v}")` and `format!("{v:e}")` give, byte for byte, at
//! about half the cost: formatting the records' numbers is most of what the writer threads do,
//! and they share the cores with the loop (`docs/performance.md`, "CSV numbers without std's
//! formatter").
//!
//! Both std and [`zmij`] print the shortest digits that read back to the same `f64`. They differ
//! only when two such digit strings are equally near the value (std takes the larger last digit,
//! zmij the even one), which needs a value whose exact decimal expansion has at most 18 digits; those values,
//! integers among them, go to std. Where zmij's layout is std's (its fixed form for `{}`, its
//! negative exponents for `{:e}`), its text is written as it is; elsewhere its digits are laid
//! out as std lays them out.
//!
//! ```
//! let mut text = Vec::new();
//! float_text::write_plain(&mut text, 1.25e-7).unwrap();
//! assert_eq!(text, format!("{}", 1.25e-7).as_bytes());
//! ```

use std::io::{self, Write};

/// Writes `v` as `write!(out, "{v}")` does: shortest round-trip digits, no exponent.
pub fn write_plain(out: &mut impl Write, v: f64) -> io::Result<()> {
    if needs_std(v) {
        return write!(out, "{v}");
    }
    let mut buffer = zmij::Buffer::new();
    let shortest = buffer.format_finite(v).as_bytes();
    // zmij writes 1e-5 ≤ |v| < 1e16 in fixed form, which for a non-integer is std's text.
    if !shortest.contains(&b'e') {
        return out.write_all(shortest);
    }
    let Some(d) = Digits::parse(shortest) else { return write!(out, "{v}") };
    let digits = d.digits();
    let point = d.point;
    // Far from 1 the plain form is long (5e-324 is 326 characters): std writes those.
    let zeros = if point <= 0 { point.unsigned_abs() as usize } else { (point as usize).saturating_sub(digits.len()) };
    if zeros + digits.len() + 3 > Text::ROOM {
        return write!(out, "{v}");
    }
    let mut text = Text::new(d.negative);
    if point <= 0 {
        text.push(b"0.");
        text.push_zeros(zeros);
        text.push(digits);
    } else if point as usize >= digits.len() {
        text.push(digits);
        text.push_zeros(zeros);
    } else {
        let (whole, fraction) = digits.split_at(point as usize);
        text.push(whole);
        text.push(b".");
        text.push(fraction);
    }
    out.write_all(text.as_bytes())
}

/// Writes `v` as `write!(out, "{v:e}")` does: shortest round-trip digits as `d.ddde-7`, `de20`.
pub fn write_exponent(out: &mut impl Write, v: f64) -> io::Result<()> {
    if needs_std(v) {
        return write!(out, "{v:e}");
    }
    let mut buffer = zmij::Buffer::new();
    let shortest = buffer.format_finite(v).as_bytes();
    // zmij's negative exponents are std's ("1.5e-7"); its positive ones carry a '+'.
    if shortest.windows(2).any(|w| w == b"e-") {
        return out.write_all(shortest);
    }
    let Some(d) = Digits::parse(shortest) else { return write!(out, "{v:e}") };
    let digits = d.digits();
    let mut text = Text::new(d.negative);
    text.push(&digits[..1]);
    if digits.len() > 1 {
        text.push(b".");
        text.push(&digits[1..]);
    }
    let exponent = d.point - 1;
    text.push(if exponent < 0 { b"e-" } else { b"e" });
    let e = exponent.unsigned_abs();
    // |exponent| ≤ 324.
    if e >= 100 {
        text.push(&[b'0' + (e / 100) as u8]);
    }
    if e >= 10 {
        text.push(&[b'0' + (e / 10 % 10) as u8]);
    }
    text.push(&[b'0' + (e % 10) as u8]);
    out.write_all(text.as_bytes())
}

/// A number's text, built on the stack and written once.
struct Text {
    bytes: [u8; Text::ROOM],
    len: usize,
}

impl Text {
    /// Bytes a text may take: a sign, at most 17 digits, a point and zeros or an exponent.
    const ROOM: usize = 64;

    fn new(negative: bool) -> Self {
        let mut text = Self { bytes: [0; Text::ROOM], len: 0 };
        if negative {
            text.push(b"-");
        }
        text
    }

    /// Appends `part`; the callers keep within [`Text::ROOM`].
    fn push(&mut self, part: &[u8]) {
        self.bytes[self.len..self.len + part.len()].copy_from_slice(part);
        self.len += part.len();
    }

    fn push_zeros(&mut self, count: usize) {
        self.bytes[self.len..self.len + count].fill(b'0');
        self.len += count;
    }

    fn as_bytes(&self) -> &[u8] {
        &self.bytes[..self.len]
    }
}

/// Whether std must print `v`: zero, NaN, the infinities and [`may_tie`] values.
fn needs_std(v: f64) -> bool {
    v == 0.0 || !v.is_finite() || may_tie(v)
}

/// The shortest round-trip digits of a finite, non-zero `f64`, read from zmij's text.
struct Digits {
    negative: bool,
    /// The significant digits, no leading or trailing zero, in `bytes[..len]`.
    bytes: [u8; 24],
    len: usize,
    /// The value is `0.DIGITS × 10^point`.
    point: i32,
}

impl Digits {
    /// The digits of zmij's `text` ("-1.234e-7", "0.00123", "1.5e+20"); `None` if it is not
    /// such a number.
    fn parse(text: &[u8]) -> Option<Self> {
        let (negative, text) = match text.split_first() {
            Some((b'-', rest)) => (true, rest),
            _ => (false, text),
        };
        let (mantissa, exponent) = match text.iter().rposition(|&c| c == b'e') {
            Some(at) => (&text[..at], parse_exponent(&text[at + 1..])?),
            None => (text, 0),
        };
        // The text is the integer of its digits ('.' left out) times 10^(exponent − the digits
        // after the point); leading zeros do not change that integer and are dropped, trailing
        // ones are moved into the scale.
        let mut d = Self { negative, bytes: [0; 24], len: 0, point: 0 };
        let mut after_point: Option<i32> = None;
        for &c in mantissa {
            match c {
                b'.' => after_point = Some(0),
                b'0'..=b'9' => {
                    if let Some(n) = &mut after_point {
                        *n += 1;
                    }
                    if d.len > 0 || c != b'0' {
                        *d.bytes.get_mut(d.len)? = c;
                        d.len += 1;
                    }
                }
                _ => return None,
            }
        }
        let mut scale = exponent - after_point.unwrap_or(0);
        while d.len > 1 && d.bytes[d.len - 1] == b'0' {
            d.len -= 1;
            scale += 1;
        }
        d.point = d.len as i32 + scale;
        (d.len > 0).then_some(d)
    }

    fn digits(&self) -> &[u8] {
        &self.bytes[..self.len]
    }
}

fn parse_exponent(text: &[u8]) -> Option<i32> {
    let (negative, digits) = match text.split_first()? {
        (b'-', rest) => (true, rest),
        (b'+', rest) => (false, rest),
        _ => (false, text),
    };
    let mut e: i32 = 0;
    for &c in digits {
        if !c.is_ascii_digit() || e > 10_000 {
            return None;
        }
        e = e * 10 + i32::from(c - b'0');
    }
    Some(if negative { -e } else { e })
}

/// Whether two shortest digit strings may be equally near `v`. Such a tie needs the exact
/// decimal expansion of `v` to be one digit longer than the shortest (at most 17 digits), so at
/// most 18 significant digits. `v = m / 2^k` with `m` odd has the expansion `m·5^k / 10^k`,
/// whose significant digits are those of `m·5^k`; an integer (`k ≤ 0`) always counts as a
/// possible tie (rare in the records, and std prints it).
fn may_tie(v: f64) -> bool {
    let bits = v.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1 << 52) - 1);
    let (mantissa, exponent) = if biased == 0 { (fraction, -1074) } else { (fraction | (1 << 52), biased - 1075) };
    let zeros = mantissa.trailing_zeros() as i32;
    let (odd, k) = (mantissa >> zeros, -(exponent + zeros));
    if k <= 0 {
        return true;
    }
    // 5^26 > 10^18: beyond it, m·5^k has at least 19 digits.
    const POWERS_OF_FIVE: [u64; 26] = {
        let mut p = [1u64; 26];
        let mut i = 1;
        while i < p.len() {
            p[i] = p[i - 1] * 5;
            i += 1;
        }
        p
    };
    match POWERS_OF_FIVE.get(k as usize) {
        Some(&five_k) => u128::from(odd) * u128::from(five_k) < 1_000_000_000_000_000_000,
        None => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A xorshift stream, so a failing value can be found again.
    fn values(count: usize, mut state: u64) -> impl Iterator<Item = u64> {
        (0..count).map(move |_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        })
    }

    fn assert_as_std(v: f64) {
        let (mut ours, mut exp) = (Vec::new(), Vec::new());
        write_plain(&mut ours, v).unwrap();
        write_exponent(&mut exp, v).unwrap();
        assert_eq!(String::from_utf8(ours).unwrap(), format!("{v}"), "plain form of {v:e} ({:#x})", v.to_bits());
        assert_eq!(String::from_utf8(exp).unwrap(), format!("{v:e}"), "exponent form of {v:e} ({:#x})", v.to_bits());
    }

    #[test]
    fn edge_values_are_written_as_std_writes_them() {
        let edges = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.5,
            1e-4,
            9.99e-5,
            1e15,
            1e16,
            1e21,
            1e22,
            1e23,
            123.0,
            1234567890123456789.0,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.3,
            2.0f64.powi(-1074) * 3.0,
            9007199254740993.0,
            // Ties: the exact value lies half-way between two shortest strings.
            1_658_206_780_088_562.0 + 0.25,
            233_115_890_514_796.0 + 0.125,
            0.125,
            2.5e-3,
        ];
        for v in edges {
            assert_as_std(v);
        }
    }

    #[test]
    fn ties_go_to_std_and_values_with_long_expansions_do_not() {
        // 1658206780088562.25: "…562.2" and "…562.3" are equally near; std writes ".3", zmij ".2".
        let tie = 1_658_206_780_088_562.0 + 0.25;
        let mut zmij_text = zmij::Buffer::new();
        assert_eq!(zmij_text.format_finite(tie), "1658206780088562.2");
        assert_eq!(format!("{tie}"), "1658206780088562.3");
        assert!(may_tie(tie) && may_tie(0.125) && may_tie(3.0) && may_tie(1e300));
        assert!(!may_tie(0.1) && !may_tie(1.0 / 3.0) && !may_tie(-std::f64::consts::E) && !may_tie(5e-324));
    }

    #[test]
    fn random_bit_patterns_are_written_as_std_writes_them() {
        for bits in values(300_000, 0x9E37_79B9_7F4A_7C15) {
            assert_as_std(f64::from_bits(bits));
        }
    }

    #[test]
    fn numbers_of_the_records_magnitudes_are_written_as_std_writes_them() {
        // Angles, rates and torques from 1e-9 to 1e3, and values with few fractional bits
        // (where ties live).
        for (i, bits) in values(300_000, 0xD1B5_4A32_D192_ED03).enumerate() {
            let unit = (bits >> 11) as f64 / (1u64 << 53) as f64;
            let v = unit * 10f64.powi((i % 13) as i32 - 9);
            assert_as_std(if i % 2 == 0 { v } else { -v });
            let coarse = (v * 1024.0).round() / 1024.0 * 1e3;
            assert_as_std(coarse);
        }
    }
}
