//! The entropy coder of layout 3: integer residuals as a bucket symbol
//! (entropy coded) and the bits below the bucket's top two (stored raw),
//! one static model per channel, the models' tables in the file.
//!
//! The coder is `constriction`'s rANS (`SmallAnsCoder`: 12-bit
//! probabilities, 16-bit words) with table-lookup decoding: a maintained
//! crate made for the job, and the fastest of its decoders. The models
//! are static per file (two passes: count, then code) rather than
//! adaptive, since an adaptive model rebuilds its tables as it goes, and
//! decoding must run at tens of millions of splats a second.
use constriction::stream::model::{
    SmallContiguousCategoricalEntropyModel, SmallContiguousLookupDecoderModel,
};
use constriction::stream::stack::SmallAnsCoder;
use constriction::stream::{Decode, Encode};

/// Probabilities are fixed point over 2^12 (the lookup decoder's table).
const PRECISION: u32 = 12;
/// Residuals of magnitude code below this are their own symbol.
const DIRECT: u32 = 16;
/// Symbols of a channel: 16 direct ones, then two per bit length 5–32.
pub(super) const ALPHABET: usize = DIRECT as usize + 2 * 28;

/// The magnitude code of a signed residual (zig-zag: 0, −1, 1, −2, …).
fn zigzag(r: i32) -> u32 {
    ((r << 1) ^ (r >> 31)) as u32
}

fn unzigzag(v: u32) -> i32 {
    ((v >> 1) as i32) ^ -((v & 1) as i32)
}

/// A residual's symbol, and the raw bits below it (count, value).
pub(super) fn bucket(r: i32) -> (u8, u32, u32) {
    let v = zigzag(r);
    if v < DIRECT {
        return (v as u8, 0, 0);
    }
    let len = 32 - v.leading_zeros();
    let second = (v >> (len - 2)) & 1;
    let raw = len - 2;
    (
        (DIRECT + (len - 5) * 2 + second) as u8,
        raw,
        v & ((1 << raw) - 1),
    )
}

/// The raw bits a symbol carries.
fn raw_bits(sym: u8) -> u32 {
    let s = sym as u32;
    if s < DIRECT {
        0
    } else {
        (s - DIRECT) / 2 + 3
    }
}

/// The residual of symbol `sym` and its raw bits.
fn unbucket(sym: u8, raw: u32) -> i32 {
    let s = sym as u32;
    if s < DIRECT {
        return unzigzag(s);
    }
    let len = (s - DIRECT) / 2 + 5;
    let second = (s - DIRECT) & 1;
    let v = (1u32 << (len - 1)) | (second << (len - 2)) | raw;
    unzigzag(v)
}

/// Raw bits, least significant first.
#[derive(Default)]
pub(super) struct BitSink {
    pub(super) bytes: Vec<u8>,
    acc: u64,
    n: u32,
}

impl BitSink {
    fn put(&mut self, v: u32, bits: u32) {
        if bits == 0 {
            return;
        }
        self.acc |= (v as u64) << self.n;
        self.n += bits;
        while self.n >= 8 {
            self.bytes.push(self.acc as u8);
            self.acc >>= 8;
            self.n -= 8;
        }
    }
    pub(super) fn finish(mut self) -> Vec<u8> {
        if self.n > 0 {
            self.bytes.push(self.acc as u8);
        }
        self.bytes
    }
}

/// Reads what a [`BitSink`] wrote; past its end is an error.
pub(super) struct BitSource<'a> {
    bytes: &'a [u8],
    at: usize,
    acc: u64,
    n: u32,
}

impl<'a> BitSource<'a> {
    pub(super) fn new(bytes: &'a [u8]) -> Self {
        BitSource {
            bytes,
            at: 0,
            acc: 0,
            n: 0,
        }
    }
    fn get(&mut self, bits: u32) -> Result<u32, String> {
        if bits == 0 {
            return Ok(0);
        }
        while self.n < bits {
            let b = *self
                .bytes
                .get(self.at)
                .ok_or("the raw bits end before the splats do")?;
            self.acc |= (b as u64) << self.n;
            self.at += 1;
            self.n += 8;
        }
        let v = (self.acc & ((1u64 << bits) - 1)) as u32;
        self.acc >>= bits;
        self.n -= bits;
        Ok(v)
    }
    /// Whether every byte was read (a longer stream is a corrupt file).
    pub(super) fn done(&self) -> bool {
        self.at == self.bytes.len()
    }
}

/// What the encoder writes: the model tables, the rANS words, the raw
/// bits.
pub(super) type Streams = (Vec<u8>, Vec<u16>, Vec<u8>);

/// The encoder's side: symbols per channel collected, counted, then coded
/// in reverse (rANS is a stack), the raw bits in order.
pub(super) struct SymbolWriter {
    syms: Vec<(u8, u8)>,
    counts: Vec<[u32; ALPHABET]>,
    pub(super) raw: BitSink,
}

impl SymbolWriter {
    pub(super) fn new(channels: usize) -> Self {
        SymbolWriter {
            syms: Vec::new(),
            counts: vec![[0; ALPHABET]; channels],
            raw: BitSink::default(),
        }
    }

    /// Queues residual `r` on channel `ch`.
    pub(super) fn put(&mut self, ch: usize, r: i32) {
        let (sym, bits, v) = bucket(r);
        self.counts[ch][sym as usize] += 1;

        self.syms.push((ch as u8, sym));
        self.raw.put(v, bits);
    }

    /// The model tables (see [`write_tables`]), the rANS words and the raw
    /// bits.
    pub(super) fn finish(self) -> Result<Streams, String> {
        let probs: Vec<Vec<u16>> = self.counts.iter().map(quantise_counts).collect();
        let models = probs
            .iter()
            .map(|p| {
                (p.len() > 1)
                    .then(|| {
                        SmallContiguousCategoricalEntropyModel::from_nonzero_fixed_point_probabilities(
                            p, false,
                        )
                    })
                    .transpose()
                    .map_err(|()| "a symbol table that does not sum to 2^12".to_string())
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut coder = SmallAnsCoder::new();
        for &(ch, sym) in self.syms.iter().rev() {
            if let Some(m) = &models[ch as usize] {
                coder
                    .encode_symbol(sym as usize, m)
                    .map_err(|e| format!("rANS: {e:?}"))?;
            }
        }
        let words = coder
            .into_compressed()
            .map_err(|e| format!("rANS: {e:?}"))?;
        Ok((write_tables(&probs), words, self.raw.finish()))
    }
}

/// A channel's counts as fixed-point probabilities over [0, last used
/// symbol], each at least 1 (the contiguous model's rule), summing to
/// 2^12; empty for an unused channel, one entry for a constant one.
fn quantise_counts(c: &[u32; ALPHABET]) -> Vec<u16> {
    let Some(last) = c.iter().rposition(|&x| x > 0) else {
        return Vec::new();
    };
    if last == 0 {
        return vec![1 << PRECISION];
    }
    let total: u64 = c[..=last].iter().map(|&x| x as u64).sum();
    let free = (1u64 << PRECISION) - (last as u64 + 1);
    let mut p: Vec<u16> = c[..=last]
        .iter()
        .map(|&x| (1 + x as u64 * free / total) as u16)
        .collect();
    // the rounding's remainder to the most frequent symbol
    let sum: u32 = p.iter().map(|&x| x as u32).sum();
    let top = (0..p.len()).max_by_key(|&i| c[i]).unwrap_or(0);
    p[top] += ((1u32 << PRECISION) - sum) as u16;
    p
}

/// The tables: per channel its symbol count A (u8), then A probabilities
/// as LEB128 (one byte below 128, two up to 2^12).
fn write_tables(probs: &[Vec<u16>]) -> Vec<u8> {
    let mut out = Vec::new();
    for p in probs {
        out.push(p.len() as u8);
        for &x in p {
            let mut v = x as u32;
            loop {
                let b = (v & 0x7f) as u8;
                v >>= 7;
                if v == 0 {
                    out.push(b);
                    break;
                }
                out.push(b | 0x80);
            }
        }
    }
    out
}

/// One channel's decoding model: none for an unused or constant channel
/// (its symbol is then 0, or its one symbol).
enum Model {
    Constant(u8),
    Table(SmallContiguousLookupDecoderModel),
}

/// The decoder's side.
pub(super) struct SymbolReader<'a> {
    models: Vec<Option<Model>>,
    coder: SmallAnsCoder,
    raw: BitSource<'a>,
}

impl<'a> SymbolReader<'a> {
    /// The tables of `channels` channels from `c` (advancing it), the rANS
    /// words and the raw bits.
    pub(super) fn new(
        c: &mut super::header::Fields,
        channels: usize,
        words: Vec<u16>,
        raw: &'a [u8],
    ) -> Result<Self, String> {
        let mut models = Vec::with_capacity(channels);
        for ch in 0..channels {
            let a = c.u8()? as usize;
            if a > ALPHABET {
                return Err(format!("channel {ch}: {a} symbols (at most {ALPHABET})"));
            }
            let mut p = Vec::with_capacity(a);
            for _ in 0..a {
                let mut v = 0u32;
                for shift in [0, 7] {
                    let b = c.u8()?;
                    v |= ((b & 0x7f) as u32) << shift;
                    if b & 0x80 == 0 {
                        break;
                    }
                    if shift == 7 {
                        return Err(format!("channel {ch}: a probability over two bytes"));
                    }
                }
                p.push(v as u16);
            }
            let bad = || format!("channel {ch}: its probabilities do not sum to 2^12");
            models.push(match a {
                0 => None,
                1 if p[0] == 1 << PRECISION => Some(Model::Constant(0)),
                1 => return Err(bad()),
                _ => Some(Model::Table(
                    SmallContiguousLookupDecoderModel::from_nonzero_fixed_point_probabilities(
                        &p, false,
                    )
                    .map_err(|()| bad())?,
                )),
            });
        }
        let coder = SmallAnsCoder::from_compressed(words)
            .map_err(|_| "the rANS words end in a zero word".to_string())?;
        Ok(SymbolReader {
            models,
            coder,
            raw: BitSource::new(raw),
        })
    }

    /// The next residual on channel `ch`.
    #[inline]
    pub(super) fn get(&mut self, ch: usize) -> Result<i32, String> {
        let sym = match &self.models[ch] {
            None => return Err(format!("channel {ch} has no symbols in this file")),
            Some(Model::Constant(s)) => *s,
            Some(Model::Table(m)) => match self.coder.decode_symbol(m) {
                Ok(s) => s as u8,
                Err(e) => return Err(format!("rANS: {e:?}")),
            },
        };
        let raw = self.raw.get(raw_bits(sym))?;
        Ok(unbucket(sym, raw))
    }

    /// Whether both streams were read to their ends.
    pub(super) fn done(&self) -> bool {
        self.coder.is_empty() && self.raw.done()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buckets_round_trip_every_size() {
        let mut r: Vec<i32> = (-70..70).collect();
        r.extend([i32::MIN, i32::MAX, 1 << 20, -(1 << 20) - 7, 123_456_789]);
        for x in r {
            let (sym, bits, v) = bucket(x);
            assert!((sym as usize) < ALPHABET);
            assert_eq!(raw_bits(sym), bits, "{x}");
            assert_eq!(unbucket(sym, v), x, "{x}");
        }
    }

    #[test]
    fn probabilities_sum_to_the_precision_and_cover_what_occurs() {
        let mut c = [0u32; ALPHABET];
        c[0] = 1_000_000;
        c[3] = 1;
        c[40] = 7;
        let p = quantise_counts(&c);
        assert_eq!(p.len(), 41);
        assert_eq!(p.iter().map(|&x| x as u32).sum::<u32>(), 1 << PRECISION);
        assert!(p.iter().all(|&x| x >= 1));
    }
}
