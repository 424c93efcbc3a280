//! The grammar recompiled for the branch-free mapping loop.
//!
//! Random genomes make the symbol sequence of a derivation random, so a loop that pops one
//! symbol at a time and branches on its kind (terminal, separator, non-terminal)
//! mispredicts a branch for most symbols, and that, not the arithmetic, bounded the old
//! mapper. Here a production is cut into *segments*: a terminal run (perhaps empty, with
//! the separators around it as flags), then one non-terminal (or none, which pops). Every
//! step of the loop does the same work, a fixed-size copy of the terminal, `codon mod k`
//! and a fixed-size copy of the production's remaining segments, and chooses between
//! "continue with the production's first segment" and "pop" by a conditional move. The
//! only branches left are the rare ones: codons exhausted, a count limit passed, the end.
//!
//! A segment carries what its non-terminal's expansion needs (first production, `k`, the
//! fast-modulo constant, the count limit), so the loop never looks a rule up; a production
//! stores its first segment inline, so the next step never waits for a stack round trip.
//! Grammars that do not fit the fixed sizes below keep the general loop.

use crate::grammar::{Grammar, SEP, TERM};
use crate::mapper::MAX_LIMITS;

/// Bytes of a terminal run copied at once (longer runs: no fast tables).
pub(crate) const CHUNK: usize = 48;
/// Segments of a production after its first, copied at once.
pub(crate) const REST: usize = 8;

/// Bit layout of [`Seg::w`].
pub(crate) const FIRST_PROD: u64 = 0xffff;
pub(crate) const K_SHIFT: u32 = 16;
pub(crate) const RUN_SHIFT: u32 = 32;
/// A separator is pending before the terminal run.
pub(crate) const SEP_A: u32 = 48;
/// The run is not empty (writing it clears a pending separator).
pub(crate) const HAS_LIT: u32 = 49;
/// A separator is pending after the run, before the non-terminal.
pub(crate) const SEP_B: u32 = 50;
/// The non-terminal reads a codon (every real one does; "none" does not).
pub(crate) const CONSUME: u32 = 51;
/// No non-terminal: continue with the segment on top of the stack.
pub(crate) const POP: u64 = 1 << 52;
/// The stack's bottom: the derivation is complete.
pub(crate) const END: u64 = 1 << 53;
/// The count limits are counted in one word, a byte per limit: byte `i` starts at
/// `127 - max` and a segment adds one to its rule's byte, so passing the limit sets the
/// byte's top bit (limits up to 127; the word has room for [`MAX_LIMITS`]).
pub(crate) const OVER: u64 = 0x8080_8080_8080_8080;
const _: () = assert!(MAX_LIMITS <= 8);

/// One step: `m` is the fast-modulo constant of the non-terminal's `k`; `w` packs the
/// fields above; `inc` is what the non-terminal adds to the count word (see [`OVER`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Seg {
    pub m: u64,
    pub w: u64,
    pub inc: u64,
}

/// A production: its first segment, the ids of the others in reverse (as they are pushed),
/// and how many there are. One cache line.
///
/// The tables below have power-of-two lengths, so that the loop indexes them through a
/// mask and needs no bounds check.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(crate) struct Prod {
    pub first: Seg,
    pub rest: [u16; REST],
    pub n_rest: u64,
}

/// A terminal run padded to [`CHUNK`] bytes, so that it is copied as a fixed size (a few
/// vector moves, no `memcpy` call), and its length. One cache line.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(crate) struct Run {
    pub bytes: [u8; CHUNK],
    pub len: u64,
}

/// The tables of the branch-free loop.
#[derive(Clone, Debug)]
pub(crate) struct Segments {
    /// Segments by id; id 0 is the end marker kept at the bottom of the stack.
    pub segs: Box<[Seg]>,
    /// The grammar's productions, then one empty production that "none" expands.
    pub prods: Box<[Prod]>,
    pub start: Seg,
    /// Terminal run `r` as written (`2r`) and after a separator (`2r + 1`), padded; run 0
    /// is empty.
    pub runs: Box<[Run]>,
    /// The count word before the first expansion.
    pub counts0: u64,
}

/// `u64::MAX / k + 1`: Lemire's constant, `codon mod k` = high word of
/// `(m * codon mod 2^64) * k` (exact for 32-bit codons; `k = 1` gives `m = 0`).
pub(crate) fn fastmod_constant(k: u32) -> u64 {
    (u64::MAX / k.max(1) as u64).wrapping_add(1)
}

/// Builder state: what has been seen of the segment being formed.
#[derive(Default)]
struct Open {
    sep_a: bool,
    lit: Option<u32>,
    sep_b: bool,
}

impl Segments {
    /// Recompiles `g`, or `None` when it does not fit the fixed sizes (then the general
    /// loop maps it).
    pub(crate) fn build(g: &Grammar) -> Option<Segments> {
        let n_prods = g.prod_start.len() - 1;
        // Terminal runs: 0 is empty, grammar terminal t is run t + 1.
        let empty = Run {
            bytes: [0; CHUNK],
            len: 0,
        };
        let mut runs = vec![empty; 2];
        for &(a, b) in &g.terms {
            let plain = &g.pool.as_bytes()[a as usize..b as usize];
            let mut spaced = g.sep.as_bytes().to_vec();
            spaced.extend_from_slice(plain);
            for bytes in [plain, &spaced[..]] {
                if bytes.len() > CHUNK {
                    return None;
                }
                let mut run = empty;
                run.bytes[..bytes.len()].copy_from_slice(bytes);
                run.len = bytes.len() as u64;
                runs.push(run);
            }
        }
        if runs.len() > 1 << 16 || n_prods + 1 > 1 << 16 {
            return None;
        }
        let empty_prod = n_prods as u64;
        let nt_seg = |nt: u32, open: &Open| -> Option<Seg> {
            let h = &g.hot[nt as usize];
            if h.n_prods >= 1 << 16 {
                return None;
            }
            Some(Seg {
                m: h.fastmod,
                w: flags(open) | h.first_prod as u64 | (h.n_prods as u64) << K_SHIFT | 1 << CONSUME,
                inc: match h.counter {
                    0 => 0,
                    c => 1 << (8 * (c - 1)),
                },
            })
        };
        let pop_seg = |open: &Open| Seg {
            m: 0,
            w: flags(open) | empty_prod | 1 << K_SHIFT | POP,
            inc: 0,
        };
        let end = Seg {
            m: 0,
            w: END,
            inc: 0,
        };
        let mut segs = vec![end];
        let mut prods = Vec::with_capacity(n_prods + 1);
        for p in 0..n_prods {
            let mut own: Vec<Seg> = Vec::new();
            let mut open = Open::default();
            for &s in g.prod_syms(p).iter().rev() {
                if s & SEP != 0 {
                    if open.lit.is_none() {
                        open.sep_a = true;
                    } else {
                        open.sep_b = true;
                    }
                } else if s & TERM != 0 {
                    if open.lit.is_some() || open.sep_b {
                        own.push(pop_seg(&open));
                        open = Open::default();
                    }
                    open.lit = Some(s & !TERM);
                } else {
                    own.push(nt_seg(s, &open)?);
                    open = Open::default();
                }
            }
            if own.is_empty() || open.lit.is_some() || open.sep_a || open.sep_b {
                own.push(pop_seg(&open));
            }
            if own.len() - 1 > REST {
                return None;
            }
            let mut rest = [0u16; REST];
            for (slot, seg) in rest.iter_mut().zip(own[1..].iter().rev()) {
                if segs.len() >= 1 << 16 {
                    return None;
                }
                *slot = segs.len() as u16;
                segs.push(*seg);
            }
            prods.push(Prod {
                first: own[0],
                rest,
                n_rest: own.len() as u64 - 1,
            });
        }
        let empty_prod_rec = Prod {
            first: end,
            rest: [0; REST],
            n_rest: 0,
        };
        prods.push(empty_prod_rec);
        let mut counts0 = 0u64;
        for (i, l) in g.limits.iter().enumerate() {
            if l.max > 127 || i >= 8 {
                return None;
            }
            counts0 |= (127 - l.max as u64) << (8 * i);
        }
        Some(Segments {
            segs: pad(segs, end),
            prods: pad(prods, empty_prod_rec),
            start: nt_seg(g.start, &Open::default())?,
            runs: pad(runs, empty),
            counts0,
        })
    }
}

/// `v` padded to a power-of-two length with copies of `fill`.
fn pad<T: Copy>(mut v: Vec<T>, fill: T) -> Box<[T]> {
    v.resize(v.len().next_power_of_two(), fill);
    v.into_boxed_slice()
}

/// The separator and terminal-run bits of a segment.
fn flags(open: &Open) -> u64 {
    let run = open.lit.map_or(0, |t| 2 * (t as u64 + 1));
    run << RUN_SHIFT
        | (open.sep_a as u64) << SEP_A
        | (open.lit.is_some() as u64) << HAS_LIT
        | (open.sep_b as u64) << SEP_B
}
