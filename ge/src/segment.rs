//! The grammar recompiled for the segment mapping loop.
//!
//! The symbol-by-symbol loop pops every terminal, separator and non-terminal through the
//! stack and branches on its kind. Here a production is cut into *segments*: a terminal
//! run (perhaps empty, with the separators around it as flags), then one non-terminal or
//! none. A step writes the run with a fixed-size copy and expands the non-terminal: `codon
//! mod k`, then either push the production's other segments and go on with its first
//! (held apart from the stack), or, when every choice of the rule is a terminal run
//! (`digit`, `c_control`) or a run then such a rule (`int_1_100`), write it all and pop.
//! A segment without a non-terminal writes its run and pops. These branches follow the
//! grammar's shape, which the branch predictor largely learns; choosing between pop and
//! push with conditional moves instead measured 12 % slower, every step then doing the
//! work of both.
//!
//! A segment carries what its non-terminal's expansion needs (first production, `k`, the
//! fast-modulo constant, the count limit), so the loop never looks a rule up. Unit rules
//! are inlined (see [`Segments::build`]). Grammars that do not fit the fixed sizes below
//! keep the general loop.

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
/// No non-terminal: continue with the segment on top of the stack.
pub(crate) const POP: u64 = 1 << 52;
/// The stack's bottom: the derivation is complete.
pub(crate) const END: u64 = 1 << 53;
/// Codons of inlined unit rules read before the non-terminal's own (two bits), and all
/// codons the segment reads (three bits).
pub(crate) const UNITS_SHIFT: u32 = 54;
pub(crate) const ADV_SHIFT: u32 = 56;
/// Every choice of the non-terminal is one terminal run (`digit`, `c_control`), or a run
/// then such a rule (`int_1_100`): the step that chooses writes it all and pops.
pub(crate) const FLAT: u64 = 1 << 59;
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
/// `segs` and `runs` below have power-of-two lengths, so that the loop indexes them
/// through a mask, without a bounds check; `prods` is indexed plainly (a mask there
/// measured 4 % slower than the predicted check).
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

/// The tables of the segment loop.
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

/// A segment as built, before it is packed into a [`Seg`].
#[derive(Clone, Debug, Default, PartialEq)]
struct Spec {
    sep_a: bool,
    lit: Option<String>,
    sep_b: bool,
    nt: Option<u32>,
    /// Codons read by inlined unit rules before `nt`'s own.
    units: u32,
}

/// Most unit-rule codons one segment may carry (two bits).
const MAX_UNITS: u32 = 3;

impl Spec {
    fn is_empty(&self) -> bool {
        !self.sep_a && self.lit.is_none() && !self.sep_b && self.nt.is_none()
    }

    /// This segment with its non-terminal, a unit rule whose (inlined) production is
    /// `body`, replaced by that production: the runs are joined as the derivation would
    /// write them (`sep` between them when one is pending), the unit's codon is counted.
    fn inline(&self, body: &[Spec], sep: &str) -> Option<Vec<Spec>> {
        let head = body.first()?;
        let units = self.units + 1 + head.units;
        if units > MAX_UNITS {
            return None;
        }
        let joined = match (&self.lit, &head.lit) {
            (None, _) => Spec {
                sep_a: self.sep_a || self.sep_b || head.sep_a,
                lit: head.lit.clone(),
                sep_b: head.sep_b,
                nt: head.nt,
                units,
            },
            (Some(a), None) => Spec {
                sep_a: self.sep_a,
                lit: Some(a.clone()),
                sep_b: self.sep_b || head.sep_a || head.sep_b,
                nt: head.nt,
                units,
            },
            (Some(a), Some(b)) => Spec {
                sep_a: self.sep_a,
                lit: Some(if self.sep_b || head.sep_a {
                    format!("{a}{sep}{b}")
                } else {
                    format!("{a}{b}")
                }),
                sep_b: head.sep_b,
                nt: head.nt,
                units,
            },
        };
        let mut out = vec![joined];
        out.extend(body[1..].iter().cloned());
        Some(out)
    }
}

impl Segments {
    /// Recompiles `g`, or `None` when it does not fit the fixed sizes (then the general
    /// loop maps it).
    ///
    /// A unit rule (one choice, no count limit) still reads a codon, but its expansion is
    /// known: its production is inlined where it is used, and the segment reads the
    /// codon without a step of its own (`cedrata → c_root`, `c_action → c_exploration`).
    pub(crate) fn build(g: &Grammar) -> Option<Segments> {
        let n_prods = g.prod_start.len() - 1;
        // Each production as segments.
        let mut specs: Vec<Vec<Spec>> = (0..n_prods).map(|p| cut(g, p)).collect();
        // Inline unit rules, innermost first (a pass per nesting level; unit rules cannot
        // form a cycle, which would derive forever and is refused by the grammar).
        let unit_body = |nt: u32| -> Option<usize> {
            let h = &g.hot[nt as usize];
            (h.n_prods == 1 && h.counter == 0).then_some(h.first_prod as usize)
        };
        for _ in 0..MAX_UNITS {
            let snapshot = specs.clone();
            for prod in specs.iter_mut() {
                let mut i = 0;
                while i < prod.len() {
                    let inlined = prod[i]
                        .nt
                        .and_then(unit_body)
                        .and_then(|body| prod[i].inline(&snapshot[body], &g.sep));
                    match inlined {
                        Some(seq) if prod.len() - 1 + seq.len() <= REST + 1 => {
                            let n = seq.len();
                            prod.splice(i..=i, seq);
                            i += n;
                        }
                        _ => i += 1,
                    }
                }
            }
            if specs == snapshot {
                break;
            }
        }
        let start = Spec {
            nt: Some(g.start),
            ..Spec::default()
        };
        let start = match unit_body(g.start) {
            Some(body) => start.inline(&specs[body], &g.sep).filter(|v| v.len() == 1),
            None => None,
        }
        .and_then(|mut v| v.pop())
        .unwrap_or(start);

        // Terminal runs: 0 is empty; each distinct text as written, then after `sep`.
        let empty = Run {
            bytes: [0; CHUNK],
            len: 0,
        };
        let mut runs = vec![empty; 2];
        let mut run_ids: std::collections::HashMap<String, u64> = Default::default();
        let mut run_of = |text: &str| -> Option<u64> {
            if let Some(&id) = run_ids.get(text) {
                return Some(id);
            }
            let id = runs.len() as u64;
            for bytes in [text.to_string(), format!("{}{text}", g.sep)] {
                if bytes.len() > CHUNK {
                    return None;
                }
                let mut run = empty;
                run.bytes[..bytes.len()].copy_from_slice(bytes.as_bytes());
                run.len = bytes.len() as u64;
                runs.push(run);
            }
            run_ids.insert(text.to_string(), id);
            Some(id)
        };
        if n_prods + 1 > 1 << 16 {
            return None;
        }
        let empty_prod = n_prods as u64;
        let mut pack = |sp: &Spec| -> Option<Seg> {
            let run = match &sp.lit {
                Some(t) => run_of(t)?,
                None => 0,
            };
            let bits = run << RUN_SHIFT
                | (sp.sep_a as u64) << SEP_A
                | (sp.lit.is_some() as u64) << HAS_LIT
                | (sp.sep_b as u64) << SEP_B
                | (sp.units as u64) << UNITS_SHIFT;
            Some(match sp.nt {
                Some(nt) => {
                    let h = &g.hot[nt as usize];
                    if h.n_prods >= 1 << 16 {
                        return None;
                    }
                    Seg {
                        m: h.fastmod,
                        w: bits
                            | h.first_prod as u64
                            | (h.n_prods as u64) << K_SHIFT
                            | (sp.units as u64 + 1) << ADV_SHIFT
                            | if flat_rule(g, &specs, nt, true) {
                                FLAT
                            } else {
                                0
                            },
                        inc: match h.counter {
                            0 => 0,
                            c => 1 << (8 * (c - 1)),
                        },
                    }
                }
                None => Seg {
                    m: 0,
                    w: bits | empty_prod | 1 << K_SHIFT | POP | (sp.units as u64) << ADV_SHIFT,
                    inc: 0,
                },
            })
        };
        let end = Seg {
            m: 0,
            w: END,
            inc: 0,
        };
        let mut segs = vec![end];
        let mut prods = Vec::with_capacity(n_prods + 1);
        for own in &specs {
            if own.len() - 1 > REST {
                return None;
            }
            let mut rest = [0u16; REST];
            for (slot, sp) in rest.iter_mut().zip(own[1..].iter().rev()) {
                if segs.len() >= 1 << 16 {
                    return None;
                }
                *slot = segs.len() as u16;
                segs.push(pack(sp)?);
            }
            prods.push(Prod {
                first: pack(&own[0])?,
                rest,
                n_rest: own.len() as u64 - 1,
            });
        }
        let start = pack(&start)?;
        if runs.len() > 1 << 16 {
            return None;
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
            start,
            runs: pad(runs, empty),
            counts0,
        })
    }
}

/// A rule whose every choice is one terminal run (no unit-rule codon), or, when `nested`,
/// a terminal run then such a rule without a count limit (`int_1_100 = "9" ~ digit | …`):
/// the step that expands it writes everything and pops.
fn flat_rule(g: &Grammar, specs: &[Vec<Spec>], nt: u32, nested: bool) -> bool {
    let h = &g.hot[nt as usize];
    (h.first_prod..h.first_prod + h.n_prods).all(|p| match &specs[p as usize][..] {
        [only] if only.units == 0 => match only.nt {
            None => true,
            Some(y) => nested && g.hot[y as usize].counter == 0 && flat_rule(g, specs, y, false),
        },
        _ => false,
    })
}

/// Production `p` cut into segments: each ends at a non-terminal, the last may have
/// none; an empty production is one empty segment.
fn cut(g: &Grammar, p: usize) -> Vec<Spec> {
    let mut own: Vec<Spec> = Vec::new();
    let mut open = Spec::default();
    for &s in g.prod_syms(p).iter().rev() {
        if s & SEP != 0 {
            if open.lit.is_none() {
                open.sep_a = true;
            } else {
                open.sep_b = true;
            }
        } else if s & TERM != 0 {
            if open.lit.is_some() || open.sep_b {
                own.push(std::mem::take(&mut open));
            }
            let (a, b) = g.terms[(s & !TERM) as usize];
            open.lit = Some(g.pool[a as usize..b as usize].to_string());
        } else {
            open.nt = Some(s);
            own.push(std::mem::take(&mut open));
        }
    }
    if own.is_empty() || !open.is_empty() {
        own.push(open);
    }
    own
}

/// `v` padded to a power-of-two length with copies of `fill`.
fn pad<T: Copy>(mut v: Vec<T>, fill: T) -> Box<[T]> {
    v.resize(v.len().next_power_of_two(), fill);
    v.into_boxed_slice()
}
