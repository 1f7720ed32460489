//! LZF (Marc Lehmann's liblzf format), the compression of PCD's `binary_compressed` data.
//!
//! A stream is a sequence of chunks: a control byte `c < 32` is followed by `c + 1` literal
//! bytes; otherwise `c >> 5` is a back-reference length (7: one more length byte follows),
//! `c & 31` the high bits of the distance, and the next byte its low bits; the copy is
//! `length + 2` bytes from `distance + 1` bytes back.

use crate::error::{CalibError, Result};

/// Largest back-reference distance (13 bits).
const MAX_OFF: usize = 1 << 13;
/// Longest back-reference (`7 + 255 + 2`).
const MAX_REF: usize = (1 << 8) + (1 << 3);
/// Longest literal run.
const MAX_LIT: usize = 1 << 5;
/// Bits of the compressor's hash table.
const HASH_LOG: u32 = 14;

/// Decompresses `input` into exactly `expected` bytes; a stream that overruns, references
/// before its start or ends short is an error.
pub fn decompress(input: &[u8], expected: usize) -> Result<Vec<u8>> {
    let bad = |why: &str| CalibError::InvalidArgument(format!("LZF data: {why}"));
    // A 3-byte back-reference yields at most MAX_REF bytes: no stream expands further.
    if expected > input.len().saturating_mul(MAX_REF / 3 + 1) {
        return Err(bad(&format!(
            "{} bytes cannot decompress to the {expected} the header announces",
            input.len()
        )));
    }
    let mut out: Vec<u8> = Vec::with_capacity(expected);
    let mut ip = 0;
    while ip < input.len() {
        let ctrl = input[ip] as usize;
        ip += 1;
        if ctrl < 32 {
            let n = ctrl + 1;
            let lit = input
                .get(ip..ip + n)
                .ok_or_else(|| bad("a literal run is cut off"))?;
            if out.len() + n > expected {
                return Err(bad("more data than the header announces"));
            }
            out.extend_from_slice(lit);
            ip += n;
        } else {
            let mut len = ctrl >> 5;
            if len == 7 {
                len += *input
                    .get(ip)
                    .ok_or_else(|| bad("a length byte is cut off"))?
                    as usize;
                ip += 1;
            }
            let low = *input
                .get(ip)
                .ok_or_else(|| bad("a distance byte is cut off"))? as usize;
            ip += 1;
            let back = ((ctrl & 0x1f) << 8) + low + 1;
            let len = len + 2;
            if back > out.len() {
                return Err(bad("a back-reference points before the start"));
            }
            if out.len() + len > expected {
                return Err(bad("more data than the header announces"));
            }
            let start = out.len() - back;
            for k in 0..len {
                out.push(out[start + k]);
            }
        }
    }
    if out.len() != expected {
        return Err(bad(&format!(
            "decompressed to {} bytes, the header announces {expected}",
            out.len()
        )));
    }
    Ok(out)
}

/// Compresses `input` (greedy matching through a hash table of 3-byte prefixes).
pub fn compress(input: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(input.len() / 2 + 16);
    let mut table = vec![usize::MAX; 1 << HASH_LOG];
    let hash = |p: usize| {
        let v = u32::from(input[p]) << 16 | u32::from(input[p + 1]) << 8 | u32::from(input[p + 2]);
        (v.wrapping_mul(2_654_435_761) >> (32 - HASH_LOG)) as usize
    };
    let mut lit_start = 0;
    let mut ip = 0;
    let flush = |out: &mut Vec<u8>, lits: &[u8]| {
        for run in lits.chunks(MAX_LIT) {
            out.push((run.len() - 1) as u8);
            out.extend_from_slice(run);
        }
    };
    while ip + 2 < input.len() {
        let h = hash(ip);
        let cand = table[h];
        table[h] = ip;
        if cand != usize::MAX && ip - cand <= MAX_OFF && input[cand..cand + 3] == input[ip..ip + 3]
        {
            let max = (input.len() - ip).min(MAX_REF);
            let mut len = 3;
            while len < max && input[cand + len] == input[ip + len] {
                len += 1;
            }
            flush(&mut out, &input[lit_start..ip]);
            let off = ip - cand - 1;
            let l = len - 2;
            if l < 7 {
                out.push(((l << 5) | (off >> 8)) as u8);
            } else {
                out.push(((7 << 5) | (off >> 8)) as u8);
                out.push((l - 7) as u8);
            }
            out.push((off & 0xff) as u8);
            ip += len;
            lit_start = ip;
        } else {
            ip += 1;
        }
    }
    flush(&mut out, &input[lit_start..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_corruption() {
        let mut data: Vec<u8> = (0..5000u32).flat_map(|i| (i % 97).to_le_bytes()).collect();
        data.extend(std::iter::repeat_n(7u8, 1000));
        data.extend((0..300u32).map(|i| (i * 31 % 251) as u8));
        let c = compress(&data);
        assert!(c.len() < data.len() / 2);
        assert_eq!(decompress(&c, data.len()).unwrap(), data);
        assert_eq!(decompress(&compress(b"ab"), 2).unwrap(), b"ab");
        assert_eq!(decompress(&compress(b""), 0).unwrap(), b"");
        assert!(decompress(&c, data.len() + 1).is_err());
        assert!(decompress(&c[..c.len() - 1], data.len()).is_err());
        // A back-reference before the start.
        assert!(decompress(&[0x20, 0x05], 3).is_err());
    }
}
