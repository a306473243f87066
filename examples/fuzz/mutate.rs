//! Mutations of fuzz inputs: byte edits, tokens of the input formats, spliced seeds.

use rand::seq::SliceRandom;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Pieces of CSV and GeoJSON, and numbers at the edges of what the readers accept.
const TOKENS: &[&[u8]] = &[
    b"\"",
    b"\"\"",
    b",",
    b";",
    b"\n",
    b"\r\n",
    b"\r",
    b"#",
    b" ",
    b"\t",
    b"lon,lat,radius\n",
    b"x,y,z,radius\n",
    b"X,Y,radius_km\n",
    b"name,lon,lat,radius_km\n",
    b"radius",
    b"radius_deg",
    b"radius_rad",
    b"radius_m",
    b"lon",
    b"lat",
    b"longitude",
    b"x",
    b"NaN",
    b"inf",
    b"-inf",
    b"-0",
    b"0",
    b"1e308",
    b"1e309",
    b"4.9e-324",
    b"2.2250738585072014e-308",
    b"90",
    b"89.99999999999999",
    b"-90.0000000000001",
    b"360",
    b"-360.00000000001",
    b"1.5707963267948966",
    b"12,5",
    b"0x10",
    b"1_000",
    b"+.5",
    b"\xef\xbb\xbf",
    b"\xff",
    b"\xc3",
    b"{",
    b"}",
    b"[",
    b"]",
    b":",
    b"null",
    b"true",
    b"\"type\":\"Feature\"",
    b"\"type\":\"FeatureCollection\"",
    b"\"geometry\":{\"type\":\"Point\",\"coordinates\":[0,0]}",
    b"\"properties\":{\"radius\":1}",
    b"\"id\":",
    b"\"features\":[]",
];

/// Raw f64 values whose bit patterns are worth planting in binary inputs.
const BITS: [f64; 10] = [
    0.0,
    -0.0,
    1.0,
    f64::MIN_POSITIVE,
    5e-324,
    f64::MAX,
    f64::NAN,
    f64::INFINITY,
    1.0 + f64::EPSILON,
    std::f64::consts::FRAC_PI_2,
];

/// A random range of `len` bytes (possibly empty).
fn span(rng: &mut ChaCha8Rng, len: usize) -> std::ops::Range<usize> {
    let start = rng.gen_range(0..=len);
    let end = rng.gen_range(start..=len.min(start + 64));
    start..end
}

/// A mutant of `input`: one to four stacked edits, some drawing on `corpus`; never longer
/// than `max_len`.
pub fn mutate(
    rng: &mut ChaCha8Rng,
    input: &[u8],
    corpus: &[Vec<u8>],
    text: bool,
    max_len: usize,
) -> Vec<u8> {
    let mut out = input.to_vec();
    for _ in 0..rng.gen_range(1..=4) {
        let len = out.len();
        match rng.gen_range(0..10) {
            0 if len > 0 => {
                let k = rng.gen_range(0..len);
                out[k] ^= 1 << rng.gen_range(0..8);
            }
            1 if len > 0 => {
                let k = rng.gen_range(0..len);
                out[k] = rng.gen();
            }
            2 => {
                let k = rng.gen_range(0..=len);
                let bytes: Vec<u8> = (0..rng.gen_range(1..9)).map(|_| rng.gen()).collect();
                out.splice(k..k, bytes);
            }
            3 => {
                out.drain(span(rng, len));
            }
            4 => {
                let r = span(rng, len);
                let copy = out[r.clone()].to_vec();
                let k = rng.gen_range(0..=len);
                out.splice(k..k, copy);
            }
            5 => {
                if let Some(other) = corpus.choose(rng) {
                    let from = span(rng, other.len());
                    let to = span(rng, len);
                    out.splice(to, other[from].iter().copied());
                }
            }
            6 | 7 if text => {
                let token = TOKENS.choose(rng).expect("tokens");
                let k = rng.gen_range(0..=len);
                if rng.gen_bool(0.5) {
                    out.splice(k..k, token.iter().copied());
                } else {
                    let r = k..(k + rng.gen_range(0..8)).min(len);
                    out.splice(r, token.iter().copied());
                }
            }
            6 | 7 => {
                let bits = BITS.choose(rng).expect("bits").to_bits().to_be_bytes();
                let k = rng.gen_range(0..=len);
                let end = (k + 8).min(len);
                out.splice(k..end, bits);
            }
            8 if text => swap_lines(rng, &mut out),
            _ if len > 0 => {
                // Small arithmetic on one byte: a digit to a neighbouring digit, say.
                let k = rng.gen_range(0..len);
                out[k] = out[k].wrapping_add(rng.gen_range(1..4)).wrapping_sub(2);
            }
            _ => out.push(rng.gen()),
        }
    }
    out.truncate(max_len);
    out
}

/// Duplicate, drop or swap whole lines.
fn swap_lines(rng: &mut ChaCha8Rng, out: &mut Vec<u8>) {
    let mut lines: Vec<Vec<u8>> = out
        .split_inclusive(|&b| b == b'\n')
        .map(<[u8]>::to_vec)
        .collect();
    if lines.is_empty() {
        return;
    }
    let a = rng.gen_range(0..lines.len());
    let b = rng.gen_range(0..lines.len());
    match rng.gen_range(0..3) {
        0 => {
            let copy = lines[a].clone();
            lines.insert(b, copy);
        }
        1 => {
            lines.remove(a);
        }
        _ => lines.swap(a, b),
    }
    *out = lines.concat();
}
