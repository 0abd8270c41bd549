//! Numbers written as `Display` writes them, fast.
//!
//! The CSV files write their numbers as Rust's `Display` for `f64` does: the shortest digits
//! that parse back to the same number, in plain decimal notation (`72`, `0.5`, `0.0000001`,
//! never an exponent). `Display` finds those digits by Grisu with a Dragon fallback, at
//! about 1,200 instructions a number. Ryu (the `ryu` crate, which `csv` and `serde_json`
//! already use for their numbers) finds the shortest digits in a few hundred, but writes
//! them in its own notation (`72.0`, `1e-7`) and breaks an exact tie between two shortest
//! candidates towards the even one, where `Display` rounds it up (2^-25 =
//! 2.98023223876953125e-8: Ryu ...5312, `Display` ...5313). [`push_display`] takes Ryu's
//! digits, rounds such a tie up (detected exactly in integers, below) and lays the digits
//! out as `Display` does; the test compares the two on millions of numbers, ties included.

/// Appends `x` to `out` exactly as `format!("{x}")` would write it.
pub fn push_display(out: &mut String, x: f64) {
    if !x.is_finite() {
        use std::fmt::Write as _;
        write!(out, "{x}").expect("formatting into a String cannot fail");
        return;
    }
    if x == 0.0 {
        out.push_str(if x.is_sign_negative() { "-0" } else { "0" });
        return;
    }
    let mut buf = ryu::Buffer::new();
    let text = buf.format_finite(x.abs()).as_bytes();
    // Ryu's plain decimal notation (numbers from 1e-5 to 1e16, no exponent), `int.frac`: the
    // same text as `Display`'s but for an integer's ".0", unless the digits are the even
    // side of a tie (checked first by the exponents alone, then exactly).
    if let Some(dot) = text.iter().position(|&c| c == b'.')
        && !text.contains(&b'e')
    {
        let integer = text[dot + 1..] == *b"0";
        let body = if integer { &text[..dot] } else { text };
        // The place of the last significant digit.
        let p = if integer {
            body.iter().rev().take_while(|&&c| c == b'0').count() as i32
        } else {
            -((text.len() - dot - 1) as i32)
        };
        if !tie_is_possible(x.abs(), p) {
            if x < 0.0 {
                out.push('-');
            }
            out.push_str(std::str::from_utf8(body).expect("ASCII"));
            return;
        }
    }
    // Ryu's text: digits with an optional point, then an optional exponent `e[-]N`: the
    // value is d x 10^p with d the significant digits as an integer.
    let (mut d, mut p, mut in_frac) = (0u64, 0i32, false);
    let mut i = 0;
    while i < text.len() {
        match text[i] {
            b'.' => in_frac = true,
            b'e' => {
                let (negative, digits) = match text[i + 1] {
                    b'-' => (true, &text[i + 2..]),
                    _ => (false, &text[i + 1..]),
                };
                let e = digits
                    .iter()
                    .fold(0i32, |e, &c| e * 10 + i32::from(c - b'0'));
                p += if negative { -e } else { e };
                break;
            }
            c => {
                d = d * 10 + u64::from(c - b'0');
                p -= i32::from(in_frac);
            }
        }
        i += 1;
    }
    while d % 10 == 0 {
        d /= 10;
        p += 1;
    }
    if is_tie_below(x.abs(), d, p) {
        // The even candidate below the tie; its last digit is even, so no carry.
        d += 1;
    }
    // The significant digits, then the layout, in one ASCII buffer: at most 17 digits, 324
    // leading zeros of a subnormal or 308 trailing zeros of the largest numbers.
    let mut digits = [0u8; 20];
    let mut len = 0;
    while d > 0 {
        digits[len] = b'0' + (d % 10) as u8;
        d /= 10;
        len += 1;
    }
    digits[..len].reverse();
    let digits = &digits[..len];
    // Digits before the decimal point.
    let point = len as i32 + p;
    let mut text = [0u8; 352];
    let mut n = 0;
    let mut put = |bytes: &[u8]| {
        text[n..n + bytes.len()].copy_from_slice(bytes);
        n += bytes.len();
    };
    if x < 0.0 {
        put(b"-");
    }
    if point <= 0 {
        put(b"0.");
        for _ in 0..-point {
            put(b"0");
        }
        put(digits);
    } else if point as usize >= len {
        put(digits);
        for _ in 0..point as usize - len {
            put(b"0");
        }
    } else {
        let (a, b) = digits.split_at(point as usize);
        put(a);
        put(b".");
        put(b);
    }
    out.push_str(std::str::from_utf8(&text[..n]).expect("ASCII"));
}

/// Whether `x` (> 0) lies exactly halfway between d x 10^p and (d + 1) x 10^p. With x = m
/// 2^e, m odd: x = (2d + 1) 10^p / 2 = (2d + 1) 5^p 2^(p - 1) needs e = p - 1 (the odd
/// factor 2d + 1 carries no two), then m = (2d + 1) 5^p for p >= 0, or m 5^-p = 2d + 1 for
/// p < 0, in exact integers (an overflow means the sides differ: 2d + 1 < 2^65).
fn is_tie_below(x: f64, d: u64, p: i32) -> bool {
    if !tie_is_possible(x, p) {
        return false;
    }
    let (m, _) = odd_mantissa(x);
    let odd = 2 * u128::from(d) + 1;
    let pow5 = |k: u32| 5u128.checked_pow(k);
    if p >= 0 {
        pow5(p as u32).and_then(|f| odd.checked_mul(f)) == Some(m)
    } else {
        pow5((-p) as u32).and_then(|f| m.checked_mul(f)) == Some(odd)
    }
}

/// The first condition of [`is_tie_below`]: x = m 2^e with m odd and e = p - 1.
fn tie_is_possible(x: f64, p: i32) -> bool {
    odd_mantissa(x).1 == p - 1
}

/// x (> 0, finite) as m 2^e with m odd.
fn odd_mantissa(x: f64) -> (u128, i32) {
    let bits = x.to_bits();
    let (frac, biased) = (bits & ((1 << 52) - 1), (bits >> 52) as i32);
    let (m, e) = if biased == 0 {
        (frac, -1074)
    } else {
        (frac | (1 << 52), biased - 1075)
    };
    let t = m.trailing_zeros() as i32;
    (u128::from(m >> t), e + t)
}

#[cfg(test)]
mod tests {
    use super::push_display;

    fn same(x: f64, out: &mut String) {
        out.clear();
        push_display(out, x);
        assert_eq!(*out, format!("{x}"), "bits {:#018x}", x.to_bits());
    }

    /// Every kind of number against `Display`: the special values, the extremes of the
    /// range (subnormals, the largest finite), every power of two and its neighbours and
    /// small odd multiples of every power of two (where exact ties between two shortest
    /// candidates occur: 989 of the odd multiples up to 4,000 between 1e-5 and 1e16 alone),
    /// powers of ten, integers, and two million random bit patterns (every exponent) and
    /// numbers of the sweep's size. Fails with the tie rule removed (2^-25 and others).
    #[test]
    fn equals_display() {
        let mut out = String::new();
        for x in [
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            5e-324,
            -5e-324,
            1e-7,
            1e16,
            1e21,
            1e22,
            123456789012345680.0,
            0.1,
            0.3,
            72.0,
            -72.0,
            2f64.powi(-25),
            // A tie in Ryu's plain decimal range, 45 x 2^-22: ...570312 against ...570313.
            45.0 * 2f64.powi(-22),
            0.23808134800045228,
            -0.24435859026486323,
        ] {
            same(x, &mut out);
        }
        for e in -1074..=1023 {
            let p = 2f64.powi(e);
            same(p, &mut out);
            same(-p, &mut out);
            same(f64::from_bits(p.to_bits() + 1), &mut out);
            same(f64::from_bits(p.to_bits().saturating_sub(1)), &mut out);
            for k in (3..2000).step_by(2) {
                let x = f64::from(k) * p;
                if x.is_finite() {
                    same(x, &mut out);
                }
            }
        }
        for e in -323..=308 {
            same(format!("1e{e}").parse().unwrap(), &mut out);
        }
        for i in 0..100_000 {
            same(f64::from(i), &mut out);
            same(f64::from(i) * 0.001, &mut out);
        }
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        for _ in 0..2_000_000 {
            // xorshift64*: every bit pattern, so every exponent and sign.
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            let bits = state.wrapping_mul(0x2545_F491_4F6C_DD1D);
            same(f64::from_bits(bits), &mut out);
            // And numbers of ordinary size (the sweep's forces, margins and times).
            same((bits >> 11) as f64 / (1u64 << 40) as f64 - 2048.0, &mut out);
        }
    }
}
