//! LZF decompression (Marc Lehmann's liblzf format), for PCD's
//! `binary_compressed` payload. Hand-written: the `lzf` crate is deprecated
//! and binds the C library; the format is two instructions (a literal run,
//! or a back reference), and every read and copy here is bounds-checked,
//! so a corrupt payload is an error, never a crash or an overrun.

/// Decompresses `input` into exactly `out_len` bytes; Err with what is wrong.
pub fn decompress(input: &[u8], out_len: usize) -> Result<Vec<u8>, String> {
    // the longest instruction, a 3-byte back reference, gives 264 bytes
    if out_len > input.len().saturating_mul(88) {
        return Err(format!(
            "{} compressed bytes cannot hold the {out_len} bytes declared",
            input.len()
        ));
    }
    let mut out = Vec::with_capacity(out_len);
    let mut ip = 0usize;
    while ip < input.len() {
        let ctrl = input[ip] as usize;
        ip += 1;
        if ctrl < 32 {
            // a literal run of ctrl + 1 bytes
            let len = ctrl + 1;
            let end = ip + len;
            if end > input.len() {
                return Err("compressed data ends inside a literal run".into());
            }
            if out.len() + len > out_len {
                return Err("data decompresses past its declared size".into());
            }
            out.extend_from_slice(&input[ip..end]);
            ip = end;
        } else {
            // a back reference: len + 2 bytes from `back + 1` behind
            let mut len = ctrl >> 5;
            if len == 7 {
                let Some(&b) = input.get(ip) else {
                    return Err("compressed data ends inside a back reference".into());
                };
                len += b as usize;
                ip += 1;
            }
            let Some(&lo) = input.get(ip) else {
                return Err("compressed data ends inside a back reference".into());
            };
            ip += 1;
            let back = ((ctrl & 0x1f) << 8) + lo as usize + 1;
            let len = len + 2;
            if back > out.len() {
                return Err("a back reference points before the start".into());
            }
            if out.len() + len > out_len {
                return Err("data decompresses past its declared size".into());
            }
            let start = out.len() - back;
            for k in 0..len {
                // byte by byte: the source may overlap what is written
                let b = out[start + k];
                out.push(b);
            }
        }
    }
    if out.len() != out_len {
        return Err(format!(
            "data decompresses to {} bytes, the header declares {out_len}",
            out.len()
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::decompress;

    #[test]
    fn literals_and_overlapping_back_references() {
        // "abc" literal, then a reference of 6 bytes 3 back: "abcabc"
        let input = [2u8, b'a', b'b', b'c', (4 << 5) as u8, 2];
        assert_eq!(decompress(&input, 9).unwrap(), b"abcabcabc");
        // the run of one byte repeated through an overlapping reference
        let input = [0u8, b'x', (7 << 5) as u8, 3, 0];
        assert_eq!(decompress(&input, 13).unwrap(), vec![b'x'; 13]);
    }

    #[test]
    fn corrupt_streams_are_errors() {
        assert!(decompress(&[5, b'a'], 6).is_err()); // literal past the end
        assert!(decompress(&[(1 << 5) as u8, 9], 3).is_err()); // reference before start
        assert!(decompress(&[0, b'a'], 2).is_err()); // shorter than declared
        assert!(decompress(&[1, b'a', b'b'], 1).is_err()); // longer than declared
    }
}
