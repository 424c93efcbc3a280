//! The compact genome GP breeds: a Cedrata tree as a flat array of nodes in prefix order
//! (DEAP's `PrimitiveTree` is the same idea, a list in prefix order), held inline.
//!
//! Why: the run clones, crosses, mutates, compares and hashes trees millions of times,
//! and a [`bt_grammar::Tree`] costs about twenty heap allocations per clone. A Cedrata tree
//! has at most [`MAX_NODES`] nodes of at most [`MAX_PARAMS`] parameters, so a [`Genome`] is
//! a fixed-size `Copy` value: a clone is one memcpy, a subtree is a contiguous slice, and
//! crossover and mutation are slice splices. Conversion to and from `Tree` happens only
//! at the boundary (evaluation, checkpoints, the result), and [`Genome::write_one_line`]
//! prints the same text as `bt_grammar::print_one_line` without building the tree.
//!
//! Invariants of a genome built by this crate: the genes are one tree in prefix order
//! (every gene's `arity` children follow it); a gene is 32 bytes, its parameters held as
//! bits with their kind (int, real, signal), so that a `Value` comes back exactly and the
//! unused slots are zero; `==` on genes is the structural equality of `Tree::same`
//! (spans aside, reals compared as numbers).

use crate::shape::{Counts, MAX_NODES};
use bt_grammar::{
    ControlKind, Leaf, LeafKind, ModuleId, Node, NodeKind, Signal, Span, Tree, Value,
};
use std::fmt::Write;

/// Most parameters of a Cedrata module (`grouping`: nmin, nmax, alpha).
pub const MAX_PARAMS: usize = 3;

/// The value of an unused parameter slot (what [`Gene::param`] gives past the end).
pub const PAD: Value = Value::Int(0);

/// What a node is: a control node of a kind, or a leaf of a module.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    Control(ControlKind),
    Leaf(ModuleId),
}

/// How a parameter's value is held in a gene: its bits, and its kind in `kinds`.
const INT: u8 = 0;
const REAL: u8 = 1;
const SIGNAL: u8 = 2;
/// The bits of `Signal::Any` (a `Signal::One(k)` is `k`).
const ANY: u64 = u64::MAX;

fn encode(v: Value) -> (u64, u8) {
    match v {
        Value::Int(i) => (i as u64, INT),
        Value::Real(r) => (r.to_bits(), REAL),
        Value::Signal(Signal::Any) => (ANY, SIGNAL),
        Value::Signal(Signal::One(k)) => (k as u64, SIGNAL),
    }
}

fn decode(bits: u64, kind: u8) -> Value {
    match kind {
        REAL => Value::Real(f64::from_bits(bits)),
        SIGNAL if bits == ANY => Value::Signal(Signal::Any),
        SIGNAL => Value::Signal(Signal::One(bits as u8)),
        _ => Value::Int(bits as i64),
    }
}

/// One node of a genome: 32 bytes, so that a whole genome is 13 × 32 bytes to copy.
#[derive(Clone, Copy, Debug)]
pub struct Gene {
    pub op: Op,
    /// Children that follow in prefix order (0 for a leaf).
    pub arity: u8,
    /// Parameters held (a leaf's, in catalogue order).
    nargs: u8,
    /// Two bits per parameter: [`INT`], [`REAL`] or [`SIGNAL`]; 0 past `nargs`.
    kinds: u8,
    /// Each parameter's bits (see [`encode`]); 0 past `nargs`.
    args: [u64; MAX_PARAMS],
}

impl PartialEq for Gene {
    /// Same node, same parameters (`Tree::same` of one node: reals compare as numbers).
    fn eq(&self, other: &Gene) -> bool {
        self.op == other.op
            && self.arity == other.arity
            && self.nargs == other.nargs
            && self.kinds == other.kinds
            && (0..self.nargs()).all(|k| {
                let (a, b) = (self.args[k], other.args[k]);
                a == b || (self.kind(k) == REAL && f64::from_bits(a) == f64::from_bits(b))
            })
    }
}

impl Gene {
    /// A control node of `kind` whose `arity` children follow.
    pub fn control(kind: ControlKind, arity: usize) -> Gene {
        Gene {
            op: Op::Control(kind),
            arity: arity as u8,
            nargs: 0,
            kinds: 0,
            args: [0; MAX_PARAMS],
        }
    }
    /// A leaf of `module` with its parameters `args[..module's parameter count]`.
    pub fn leaf(module: ModuleId, args: [Value; MAX_PARAMS]) -> Gene {
        let n = module.spec().params.len().min(MAX_PARAMS);
        Gene::leaf_with(module, &args[..n])
    }
    /// A leaf of `module` holding `params` (at most [`MAX_PARAMS`]; more are dropped).
    pub fn leaf_with(module: ModuleId, params: &[Value]) -> Gene {
        let mut g = Gene {
            op: Op::Leaf(module),
            arity: 0,
            nargs: params.len().min(MAX_PARAMS) as u8,
            kinds: 0,
            args: [0; MAX_PARAMS],
        };
        for (k, v) in params.iter().enumerate().take(MAX_PARAMS) {
            g.put(k, *v);
        }
        g
    }
    fn put(&mut self, k: usize, v: Value) {
        let (bits, kind) = encode(v);
        self.args[k] = bits;
        self.kinds = (self.kinds & !(3 << (2 * k))) | (kind << (2 * k));
    }
    fn kind(&self, k: usize) -> u8 {
        (self.kinds >> (2 * k)) & 3
    }
    pub fn module(&self) -> Option<ModuleId> {
        match self.op {
            Op::Leaf(m) => Some(m),
            Op::Control(_) => None,
        }
    }
    pub fn is_control(&self) -> bool {
        matches!(self.op, Op::Control(_))
    }
    /// Number of parameters held (0 for a control node).
    pub fn nargs(&self) -> usize {
        (self.nargs as usize).min(MAX_PARAMS)
    }
    /// Parameter `k` ([`PAD`] past the end).
    pub fn param(&self, k: usize) -> Value {
        if k < self.nargs() {
            decode(self.args[k], self.kind(k))
        } else {
            PAD
        }
    }
    /// Sets parameter `k`; false (nothing changed) past the end.
    pub fn set_param(&mut self, k: usize, v: Value) -> bool {
        if k < self.nargs() {
            self.put(k, v);
            true
        } else {
            false
        }
    }
    /// The parameters, in order.
    pub fn params(&self) -> impl ExactSizeIterator<Item = Value> + '_ {
        (0..self.nargs()).map(|k| self.param(k))
    }
    /// Drops the last parameter (for tests of short leaves).
    #[cfg(test)]
    fn drop_last_param(&mut self) {
        if let Some(k) = self.nargs().checked_sub(1) {
            self.args[k] = 0;
            self.kinds &= !(3 << (2 * k));
            self.nargs -= 1;
        }
    }
}

const FILLER: Gene = Gene {
    op: Op::Leaf(ModuleId::Stop),
    arity: 0,
    nargs: 0,
    kinds: 0,
    args: [0; MAX_PARAMS],
};

/// A tree (or a subtree being built) as genes in prefix order, inline.
#[derive(Clone, Copy, Debug)]
pub struct Genome {
    genes: [Gene; MAX_NODES],
    len: u8,
}

impl PartialEq for Genome {
    /// Structural equality, as `Tree::same`.
    fn eq(&self, other: &Genome) -> bool {
        self.genes() == other.genes()
    }
}

impl Default for Genome {
    fn default() -> Genome {
        Genome::EMPTY
    }
}

impl Genome {
    pub const EMPTY: Genome = Genome {
        genes: [FILLER; MAX_NODES],
        len: 0,
    };

    /// A one-gene genome (a leaf, as a subtree).
    pub fn of(g: Gene) -> Genome {
        let mut out = Genome::EMPTY;
        out.genes[0] = g;
        out.len = 1;
        out
    }

    pub fn genes(&self) -> &[Gene] {
        &self.genes[..self.len as usize]
    }

    /// The gene at `i`, mutably (`None` past the end).
    pub fn gene_mut(&mut self, i: usize) -> Option<&mut Gene> {
        self.genes[..self.len as usize].get_mut(i)
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.len as usize
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Appends a gene; false (nothing appended) when the genome is full.
    pub fn push(&mut self, g: Gene) -> bool {
        match self.genes.get_mut(self.len as usize) {
            Some(slot) => {
                *slot = g;
                self.len += 1;
                true
            }
            None => false,
        }
    }

    /// Appends the genes of `other`; false (nothing appended) when they do not fit.
    pub fn append(&mut self, other: &Genome) -> bool {
        let (n, m) = (self.len(), other.len());
        if n + m > MAX_NODES {
            return false;
        }
        self.genes[n..n + m].copy_from_slice(other.genes());
        self.len = (n + m) as u8;
        true
    }

    /// Number of genes of the subtree rooted at `i` (0 if `i` is past the end).
    pub fn subtree_len(&self, i: usize) -> usize {
        let genes = self.genes();
        let mut need = 1usize;
        let mut k = i;
        while need > 0 {
            let Some(g) = genes.get(k) else {
                return genes.len().saturating_sub(i);
            };
            need = need - 1 + g.arity as usize;
            k += 1;
        }
        k - i
    }

    /// The subtree rooted at `i`.
    pub fn subtree(&self, i: usize) -> &[Gene] {
        let n = self.subtree_len(i);
        self.genes().get(i..i + n).unwrap_or(&[])
    }

    /// Replaces the subtree at `i` by `with` (itself one subtree): false, and nothing
    /// changed, if `i` is past the end or the result would not fit.
    pub fn replace_subtree(&mut self, i: usize, with: &[Gene]) -> bool {
        let len = self.len();
        if i >= len {
            return false;
        }
        let old = self.subtree_len(i);
        let new_len = len - old + with.len();
        if new_len > MAX_NODES {
            return false;
        }
        self.genes.copy_within(i + old..len, i + with.len());
        self.genes[i..i + with.len()].copy_from_slice(with);
        self.len = new_len as u8;
        true
    }

    /// Removes the `k`-th child subtree of the root; false if there is none.
    pub fn remove_root_child(&mut self, k: usize) -> bool {
        let len = self.len();
        let Some(i) = self.children(0).nth(k).filter(|&i| i < len) else {
            return false;
        };
        let n = self.subtree_len(i);
        self.genes.copy_within(i + n..len, i);
        self.len = (len - n) as u8;
        self.genes[0].arity -= 1;
        true
    }

    /// Indices of the children of the node at `i`, in order.
    pub fn children(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        let arity = self.genes().get(i).map_or(0, |g| g.arity as usize);
        let mut next = i + 1;
        (0..arity).map(move |_| {
            let c = next;
            next += self.subtree_len(c);
            c
        })
    }

    /// The level of every gene (root 1), by index.
    pub fn levels(&self) -> [u8; MAX_NODES] {
        let mut out = [0u8; MAX_NODES];
        // Children still expected at each level of the current path.
        let mut open = [0usize; MAX_NODES + 1];
        let mut depth = 0usize;
        for (i, g) in self.genes().iter().enumerate() {
            while depth > 0 && open[depth] == 0 {
                depth -= 1;
            }
            if depth > 0 {
                open[depth] -= 1;
            }
            out[i] = (depth + 1) as u8;
            if g.arity > 0 && depth < MAX_NODES {
                depth += 1;
                open[depth] = g.arity as usize;
            }
        }
        out
    }

    /// Action and condition leaves among `genes`.
    pub fn counts(genes: &[Gene]) -> Counts {
        let mut c = Counts::default();
        for g in genes {
            if let Op::Leaf(m) = g.op {
                match m.kind() {
                    LeafKind::Action => c.actions += 1,
                    LeafKind::Condition => c.conditions += 1,
                }
            }
        }
        c
    }

    /// The genome of a tree; an error if it has more than [`MAX_NODES`] nodes, more than 3
    /// children per node or a leaf with more than [`MAX_PARAMS`] parameters (a checked
    /// Cedrata tree has none of these).
    pub fn from_tree(t: &Tree) -> Result<Genome, String> {
        fn add(out: &mut Genome, n: &Node) -> Result<(), String> {
            let g = match &n.kind {
                NodeKind::Control { kind, children } => {
                    if children.len() > bt_grammar::check::MAX_CHILDREN {
                        return Err(format!("a control node has {} children", children.len()));
                    }
                    Gene::control(*kind, children.len())
                }
                NodeKind::Leaf(l) => {
                    if l.args.len() > MAX_PARAMS {
                        return Err(format!("{} has {} arguments", l.module, l.args.len()));
                    }
                    Gene::leaf_with(l.module, &l.args)
                }
            };
            if !out.push(g) {
                return Err(format!("more than {MAX_NODES} nodes"));
            }
            for c in n.children() {
                add(out, c)?;
            }
            Ok(())
        }
        let mut out = Genome::EMPTY;
        add(&mut out, &t.root)?;
        Ok(out)
    }

    /// The checked tree (spans empty).
    pub fn to_tree(&self) -> Tree {
        Tree::new(build(self.genes(), &mut 0))
    }

    /// Overwrites `t` with this genome's tree, reusing the vectors `t` already holds
    /// where the shapes agree: the run rebuilds the trees it sends to the evaluator every
    /// generation, and a fresh `Tree` costs about twenty allocations.
    pub fn write_tree(&self, t: &mut Tree) {
        fn fill(n: &mut Node, genes: &[Gene], i: &mut usize) {
            let Some(g) = genes.get(*i) else { return };
            n.span = Span::NONE;
            match (g.op, &mut n.kind) {
                (Op::Control(k), NodeKind::Control { kind, children }) => {
                    *i += 1;
                    *kind = k;
                    let arity = g.arity as usize;
                    children.truncate(arity);
                    for c in children.iter_mut() {
                        fill(c, genes, i);
                    }
                    while children.len() < arity {
                        children.push(build(genes, i));
                    }
                }
                (Op::Leaf(m), NodeKind::Leaf(l)) => {
                    *i += 1;
                    l.module = m;
                    let n = g.nargs();
                    if l.args.len() == n {
                        for (a, v) in l.args.iter_mut().zip(g.params()) {
                            *a = v;
                        }
                    } else {
                        l.args.clear();
                        l.args.extend(g.params());
                    }
                    if l.arg_spans.len() == n {
                        l.arg_spans.fill(Span::NONE);
                    } else {
                        l.arg_spans.clear();
                        l.arg_spans.resize(n, Span::NONE);
                    }
                }
                _ => *n = build(genes, i),
            }
        }
        fill(&mut t.root, self.genes(), &mut 0);
    }

    /// Appends the canonical one-line text of the tree (`bt_grammar::print_one_line`'s).
    ///
    /// The text is assembled in a reused buffer from fixed pieces copied as whole chunks
    /// (the trivial fitness of the GP benchmark is this text's length, so it runs once per
    /// offspring); [`Genome::write_one_line_plain`] writes the same text when a piece or
    /// the text does not fit.
    pub fn write_one_line(&self, out: &mut String) {
        let Some(pieces) = pieces() else {
            return self.write_one_line_plain(out);
        };
        thread_local! {
            // Reused, so that no call clears 2 kB.
            static BYTES: std::cell::RefCell<Vec<u8>> = const { std::cell::RefCell::new(Vec::new()) };
        }
        BYTES.with_borrow_mut(|bytes| {
            if bytes.len() < BUF {
                bytes.resize(BUF, 0);
            }
            let mut buf = Buf {
                bytes,
                pos: 0,
                full: false,
            };
            self.assemble(pieces, &mut buf);
            match std::str::from_utf8(buf.bytes.get(..buf.pos).unwrap_or(&[])) {
                Ok(text) if !buf.full => out.push_str(text),
                _ => self.write_one_line_plain(out),
            }
        })
    }

    /// The fast printer's work: the text into `buf` (`buf.full` if it did not fit or a
    /// leaf lacks parameters).
    fn assemble(&self, pieces: &Pieces, buf: &mut Buf<'_>) {
        let mut open = [0u8; MAX_NODES];
        let mut depth = 0usize;
        for g in self.genes() {
            if let Some(left) = depth.checked_sub(1).and_then(|d| open.get_mut(d)) {
                *left = left.saturating_sub(1);
                buf.byte(b' ');
            }
            match g.op {
                Op::Control(kind) => {
                    let Some(open_text) = pieces.control.get(kind as usize) else {
                        buf.full = true;
                        return;
                    };
                    buf.piece(open_text);
                    if let Some(slot) = open.get_mut(depth) {
                        *slot = g.arity;
                        depth += 1;
                    }
                }
                Op::Leaf(m) => match pieces.leaf.get(m as usize).and_then(|p| p.split_last()) {
                    Some((close, before)) if before.len() == g.nargs() => {
                        for (text, v) in before.iter().zip(g.params()) {
                            buf.piece(text);
                            buf.value(v);
                        }
                        buf.piece(close);
                    }
                    _ => {
                        buf.full = true;
                        return;
                    }
                },
            }
            while depth > 0 && open[depth - 1] == 0 {
                buf.byte(b' ');
                buf.byte(b'}');
                depth -= 1;
            }
        }
    }

    /// [`Genome::write_one_line`]'s text written straight into the `String`, node by node
    /// as the grammar's printer does (the reference the fast printer is tested against).
    pub fn write_one_line_plain(&self, out: &mut String) {
        // Children still to print of each open control node on the current path.
        let mut open = [0u8; MAX_NODES];
        let mut depth = 0usize;
        for g in self.genes() {
            if let Some(left) = depth.checked_sub(1).and_then(|d| open.get_mut(d)) {
                *left = left.saturating_sub(1);
                out.push(' ');
            }
            match g.op {
                Op::Control(kind) => {
                    out.push_str(kind.keyword());
                    out.push_str(" {");
                    if let Some(slot) = open.get_mut(depth) {
                        *slot = g.arity;
                        depth += 1;
                    }
                }
                Op::Leaf(m) => {
                    // As the grammar's printer: every parameter there is, in order.
                    let spec = m.spec();
                    out.push_str(spec.name);
                    if !spec.params.is_empty() {
                        out.push('(');
                        for (k, (p, v)) in spec.params.iter().zip(g.params()).enumerate() {
                            if k > 0 {
                                out.push_str(", ");
                            }
                            out.push_str(p.name);
                            out.push_str(" = ");
                            write_value(out, v);
                        }
                        out.push(')');
                    }
                }
            }
            while depth > 0 && open[depth - 1] == 0 {
                out.push_str(" }");
                depth -= 1;
            }
        }
    }

    /// The canonical one-line text.
    pub fn one_line(&self) -> String {
        let mut s = String::with_capacity(512);
        self.write_one_line(&mut s);
        s
    }

    /// FNV-1a over the genes' structure and parameter bits; equal genomes hash equal
    /// (but for `0.0` and `-0.0`, which compare equal: then the genomes are taken as
    /// different, as the tree hash did).
    pub fn hash64(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut mix = |x: u64| h = (h ^ x).wrapping_mul(0x0000_0100_0000_01b3);
        for g in self.genes() {
            match g.op {
                Op::Control(kind) => {
                    mix(0x100 + kind as u64);
                    mix(g.arity as u64);
                }
                Op::Leaf(m) => {
                    mix(0x200 + m as u64 + ((g.kinds as u64) << 8));
                    for &bits in &g.args[..g.nargs()] {
                        mix(bits);
                    }
                }
            }
        }
        h
    }

    /// Checks the prefix layout and padding, then every Cedrata constraint
    /// ([`crate::shape::validate`] on the tree); the message says what fails.
    pub fn validate(&self) -> Result<(), String> {
        if self.is_empty() {
            return Err("an empty genome".into());
        }
        if self.subtree_len(0) != self.len() {
            return Err(format!(
                "the root spans {} of {} genes",
                self.subtree_len(0),
                self.len()
            ));
        }
        for g in self.genes() {
            let n = g.nargs();
            let pad_ok = g.args[n..].iter().all(|&b| b == 0) && (g.kinds >> (2 * n)) == 0;
            match g.op {
                Op::Control(_) if g.nargs != 0 || !pad_ok => {
                    return Err("a control gene has parameters".into())
                }
                Op::Leaf(m) if g.arity != 0 => return Err(format!("leaf {m} has children")),
                Op::Leaf(m) if !pad_ok => return Err(format!("leaf {m}: unused slots not empty")),
                _ => {}
            }
        }
        crate::shape::validate(&self.to_tree())
    }
}

/// The node of the subtree at `genes[*i]`, `*i` moved past it.
fn build(genes: &[Gene], i: &mut usize) -> Node {
    let Some(g) = genes.get(*i) else {
        // Only a genome cut short gets here; it becomes an empty sequence.
        return Node::control(ControlKind::Sequence, Vec::new());
    };
    *i += 1;
    match g.op {
        Op::Control(kind) => {
            let children = (0..g.arity).map(|_| build(genes, i)).collect();
            Node::control(kind, children)
        }
        Op::Leaf(m) => Node::leaf(Leaf::new(m, g.params().collect())),
    }
}

/// Longest fixed piece of text (`inverted_neighborhood_count(eta = ` is 34 bytes).
const CHUNK: usize = 48;
/// Longest text the fast printer assembles (a valid tree prints in under 1 kB).
const BUF: usize = 2048;

/// A fixed piece of text, padded so that it is copied as one `CHUNK`-byte move.
#[derive(Clone, Copy)]
struct Piece {
    bytes: [u8; CHUNK],
    len: u8,
}

impl Piece {
    fn new(s: &str) -> Option<Piece> {
        let mut bytes = [0u8; CHUNK];
        bytes.get_mut(..s.len())?.copy_from_slice(s.as_bytes());
        Some(Piece {
            bytes,
            len: s.len() as u8,
        })
    }
}

struct Pieces {
    /// By `ModuleId`: [`leaf_texts`] (a parameterless module: its name alone).
    leaf: Vec<Vec<Piece>>,
    /// By control kind (`ControlKind::ALL` order): `keyword {`.
    control: Vec<Piece>,
}

/// The pieces, built once; `None` if one does not fit a chunk (then the plain printer).
fn pieces() -> Option<&'static Pieces> {
    static PIECES: std::sync::OnceLock<Option<Pieces>> = std::sync::OnceLock::new();
    PIECES
        .get_or_init(|| {
            let leaf = ModuleId::ALL
                .into_iter()
                .map(|m| match leaf_texts(m) {
                    t if t.is_empty() => Some(vec![Piece::new(m.name())?]),
                    t => t.iter().map(|s| Piece::new(s)).collect(),
                })
                .collect::<Option<Vec<_>>>()?;
            let control = ControlKind::ALL
                .iter()
                .map(|k| Piece::new(&format!("{} {{", k.keyword())))
                .collect::<Option<Vec<_>>>()?;
            Some(Pieces { leaf, control })
        })
        .as_ref()
}

/// The fast printer's stack buffer; `full` once something did not fit.
struct Buf<'a> {
    bytes: &'a mut [u8],
    pos: usize,
    full: bool,
}

impl Buf<'_> {
    fn piece(&mut self, p: &Piece) {
        match self.bytes.get_mut(self.pos..self.pos + CHUNK) {
            Some(dst) => {
                dst.copy_from_slice(&p.bytes);
                self.pos += p.len as usize;
            }
            None => self.full = true,
        }
    }
    fn byte(&mut self, b: u8) {
        match self.bytes.get_mut(self.pos) {
            Some(d) => {
                *d = b;
                self.pos += 1;
            }
            None => self.full = true,
        }
    }
    fn digits(&mut self, x: u32) {
        let mut d = [0u8; 3];
        let n = small_digits(&mut d, x);
        for &b in &d[3 - n..] {
            self.byte(b);
        }
    }
    fn value(&mut self, v: Value) {
        match v {
            Value::Int(i) if (0..1000).contains(&i) => self.digits(i as u32),
            Value::Real(r) => match grid_hundredths(r) {
                Some(k) => {
                    self.digits(k / 100);
                    self.byte(b'.');
                    let frac = k % 100;
                    self.byte(b'0' + (frac / 10) as u8);
                    if frac % 10 != 0 {
                        self.byte(b'0' + (frac % 10) as u8);
                    }
                }
                None => {
                    let _ = write!(self, "{r:?}");
                }
            },
            Value::Signal(Signal::Any) => {
                for &b in b"any" {
                    self.byte(b);
                }
            }
            Value::Signal(Signal::One(s)) => self.digits(s as u32),
            Value::Int(i) => {
                let _ = write!(self, "{i}");
            }
        }
    }
}

impl std::fmt::Write for Buf<'_> {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        for b in s.bytes() {
            self.byte(b);
        }
        Ok(())
    }
}

/// The fixed text of a module's leaf: the piece before each value (`grouping(nmin = `,
/// `, nmax = `, `, alpha = `), then `)`; empty for a module without parameters.
fn leaf_texts(m: ModuleId) -> Vec<String> {
    let spec = m.spec();
    if spec.params.is_empty() {
        return Vec::new();
    }
    let mut out: Vec<String> = spec
        .params
        .iter()
        .enumerate()
        .map(|(k, p)| match k {
            0 => format!("{}({} = ", spec.name, p.name),
            _ => format!(", {} = ", p.name),
        })
        .collect();
    out.push(")".to_string());
    out
}

/// A value as the canonical printer writes it (`bt_grammar::printer::value_text`), without
/// an intermediate `String`.
fn write_value(out: &mut String, v: Value) {
    match v {
        Value::Int(i) => write_int(out, i),
        Value::Real(r) => write_real(out, r),
        Value::Signal(Signal::Any) => out.push_str("any"),
        Value::Signal(Signal::One(s)) => write_int(out, s as i64),
    }
}

fn write_int(out: &mut String, i: i64) {
    if (0..1000).contains(&i) {
        let mut buf = [0u8; 3];
        let n = small_digits(&mut buf, i as u32);
        for &b in &buf[3 - n..] {
            out.push(b as char);
        }
    } else {
        let _ = write!(out, "{i}");
    }
}

/// Writes `x < 1000` right-aligned in `buf`; returns how many digits.
fn small_digits(buf: &mut [u8; 3], x: u32) -> usize {
    buf[2] = b'0' + (x % 10) as u8;
    buf[1] = b'0' + (x / 10 % 10) as u8;
    buf[0] = b'0' + (x / 100 % 10) as u8;
    if x >= 100 {
        3
    } else if x >= 10 {
        2
    } else {
        1
    }
}

/// `k` when `r` is exactly the double nearest `k / 100` for `0 <= k < 100 000` (every
/// real GP draws, on the catalogue's grid of at most 2 decimals). Rust's shortest
/// round-trip form (`{:?}`, the printer's) of such a value is that decimal with trailing
/// zeros dropped: no shorter decimal lies within its rounding interval, and `{:?}` uses
/// no exponent in `[1e-4, 1e16)`.
fn grid_hundredths(r: f64) -> Option<u32> {
    // Truncating `r * 100 + 0.5` rounds a non-negative value; the check makes any wrong
    // guess `None` (the slow path), never a wrong text.
    let guess = r * 100.0 + 0.5;
    if !(r.is_sign_positive() && guess < 100_000.0) {
        return None;
    }
    let k = guess as u32;
    ((k as f64 / 100.0).to_bits() == r.to_bits()).then_some(k)
}

/// `{:?}` of a real, the canonical printer's form.
fn write_real(out: &mut String, r: f64) {
    match grid_hundredths(r) {
        Some(k) => {
            write_int(out, (k / 100) as i64);
            out.push('.');
            let frac = k % 100;
            out.push((b'0' + (frac / 10) as u8) as char);
            if frac % 10 != 0 {
                out.push((b'0' + (frac % 10) as u8) as char);
            }
        }
        None => {
            let _ = write!(out, "{r:?}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Tree {
        bt_grammar::parse_and_check(s).unwrap()
    }

    #[test]
    fn round_trips_and_prints_as_the_grammar() {
        for src in [
            "selector { stop }",
            "sequence { selector* { black_floor(beta = 0.5) stop } exploration(tau = 5) }",
            "sequence* { grouping(nmin = 3, nmax = 7, alpha = 1.97) meeting(s = any, dmin = 10.5, alpha = 1.0) }",
            "selector { fixed_probability(beta = 0.1234567890123456789) fixed_probability(beta = 0.0) }",
            "selector { fixed_probability(beta = 0.0000001) fixed_probability(beta = 0.995) }",
            "selector { selector { stop stop exploration } selector { black_floor grey_floor white_floor } selector { stop black_floor } }",
        ] {
            let t = parse(src);
            let g = Genome::from_tree(&t).unwrap();
            assert!(g.to_tree().same(&t), "{src}");
            assert_eq!(g.one_line(), bt_grammar::print_one_line(&t), "{src}");
            let mut plain = String::new();
            g.write_one_line_plain(&mut plain);
            assert_eq!(plain, g.one_line(), "{src}");
            g.validate().unwrap();
            assert_eq!(Genome::from_tree(&g.to_tree()).unwrap(), g);
        }
    }

    #[test]
    fn fixed_texts_are_the_catalogues() {
        // the fast printer finds a kind's and a module's pieces by discriminant
        for (i, k) in ControlKind::ALL.into_iter().enumerate() {
            assert_eq!(k as usize, i);
        }
        for (i, m) in ModuleId::ALL.into_iter().enumerate() {
            assert_eq!(m as usize, i);
        }
        for m in ModuleId::ALL {
            let spec = m.spec();
            let args: Vec<Value> = spec.params.iter().map(|p| p.default).collect();
            let mut a = [PAD; MAX_PARAMS];
            a[..args.len()].copy_from_slice(&args);
            let g = Genome::of(Gene::leaf(m, a));
            let leaf = bt_grammar::Leaf::new(m, args);
            assert_eq!(g.one_line(), bt_grammar::printer::leaf_text(&leaf));
            // a leaf short of parameters prints as the grammar prints it
            let mut short = g;
            if let Some(x) = short.gene_mut(0) {
                x.drop_last_param();
            }
            let t = short.to_tree();
            assert_eq!(short.one_line(), bt_grammar::print_one_line(&t));
        }
    }

    #[test]
    fn write_tree_overwrites_whatever_tree_it_reuses() {
        let srcs = [
            "selector { stop }",
            "sequence { selector* { black_floor(beta = 0.5) stop } exploration(tau = 5) }",
            "sequence* { grouping(nmin = 3, nmax = 7, alpha = 1.97) selector { stop emit_signal(s = 2) } }",
            "selector { selector { stop stop exploration } selector { black_floor grey_floor white_floor } selector { stop black_floor } }",
        ];
        for a in srcs {
            for b in srcs {
                let mut t = parse(a);
                let g = Genome::from_tree(&parse(b)).unwrap();
                g.write_tree(&mut t);
                assert!(t.same(&parse(b)), "{a} -> {b}");
                assert_eq!(t, g.to_tree(), "spans cleared too");
            }
        }
    }

    #[test]
    fn reals_print_as_rust_debug() {
        let mut x = 0u64;
        for k in 0..100_000 {
            for r in [
                k as f64 / 100.0,
                k as f64 / 10.0,
                k as f64 * 0.01,
                k as f64 / 7.0,
            ] {
                let mut s = String::new();
                write_real(&mut s, r);
                assert_eq!(s, format!("{r:?}"));
                x += s.len() as u64;
            }
        }
        for r in [-0.0, -1.5, 1e-7, 1e300, f64::NAN, f64::INFINITY, 0.1 + 0.2] {
            let mut s = String::new();
            write_real(&mut s, r);
            assert_eq!(s, format!("{r:?}"));
        }
        assert!(x > 0);
        for i in [-5, 0, 7, 10, 99, 100, 999, 1000, 123_456] {
            let mut s = String::new();
            write_int(&mut s, i);
            assert_eq!(s, i.to_string());
        }
    }

    #[test]
    fn subtrees_levels_and_splices() {
        let t =
            parse("sequence { selector { black_floor(beta = 0.5) stop } exploration(tau = 5) }");
        let mut g = Genome::from_tree(&t).unwrap();
        assert_eq!(g.len(), 5);
        assert_eq!(g.subtree_len(0), 5);
        assert_eq!(g.subtree_len(1), 3);
        assert_eq!(g.subtree_len(4), 1);
        assert_eq!(&g.levels()[..5], &[1, 2, 3, 3, 2]);
        assert_eq!(g.children(0).collect::<Vec<_>>(), vec![1, 4]);
        assert_eq!(g.hash64(), Genome::from_tree(&t).unwrap().hash64());
        let leaf = *g.subtree(4).first().unwrap();
        assert!(g.replace_subtree(1, &[leaf]));
        assert_eq!(
            g.one_line(),
            "sequence { exploration(tau = 5) exploration(tau = 5) }"
        );
        assert!(g.remove_root_child(0));
        assert_eq!(g.one_line(), "sequence { exploration(tau = 5) }");
        g.validate().unwrap();
        assert!(!g.replace_subtree(9, &[leaf]));
        // 12 nodes, the most a valid tree has (8 leaves); a subtree of 4 for a leaf is 15.
        let big = parse(
            "selector { selector { stop stop exploration } selector { black_floor grey_floor white_floor } selector { stop black_floor } }",
        );
        let mut full = Genome::from_tree(&big).unwrap();
        assert_eq!(full.len(), 12);
        let sub: Vec<Gene> = full.subtree(1).to_vec();
        let before = full;
        assert!(!full.replace_subtree(2, &sub), "15 nodes do not fit");
        assert_eq!(full, before);
        assert!(full.replace_subtree(1, &sub), "a subtree for itself fits");
    }

    #[test]
    fn genes_are_small_and_compare_as_the_tree_does() {
        assert_eq!(std::mem::size_of::<Gene>(), 32);
        let neg = Genome::from_tree(&parse("sequence { fixed_probability(beta = -0.0) }")).unwrap();
        let pos = Genome::from_tree(&parse("sequence { fixed_probability(beta = 0.0) }")).unwrap();
        assert!(neg.to_tree().same(&pos.to_tree()));
        assert_eq!(neg, pos, "0.0 == -0.0, as in Tree::same");
        assert_eq!(
            neg.one_line(),
            "sequence { fixed_probability(beta = -0.0) }"
        );
        let any = Genome::from_tree(&parse("sequence { meeting(s = any) }")).unwrap();
        let one = Genome::from_tree(&parse("sequence { meeting(s = 1) }")).unwrap();
        assert_ne!(any, one);
        assert_eq!(any.genes()[1].param(0), Value::Signal(Signal::Any));
        assert_eq!(one.genes()[1].param(0), Value::Signal(Signal::One(1)));
        assert_eq!(any.genes()[1].param(7), PAD);
    }

    #[test]
    fn invalid_layouts_are_reported() {
        let t = parse("sequence { stop black_floor }");
        let mut g = Genome::from_tree(&t).unwrap();
        g.gene_mut(0).unwrap().arity = 3;
        assert!(g.validate().is_err());
        let mut g = Genome::from_tree(&t).unwrap();
        g.gene_mut(1).unwrap().args[0] = 1;
        assert!(g.validate().is_err());
    }
}
