//! The syntax tree: exactly what the text says, with a span on every node, parameter name
//! and value. Nothing is checked yet: any depth, any number of children, any leaf name and
//! parameter. The checker ([`crate::check()`]) turns it into a [`crate::tree::Tree`] or
//! explains, in Cedrata's terms, why it cannot.

use crate::tree::{ControlKind, Span};

#[derive(Clone, Debug, PartialEq)]
pub struct SyntaxTree {
    pub root: SNode,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SNode {
    pub kind: SNodeKind,
    /// The whole node, from its first to its last character.
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum SNodeKind {
    Control {
        kind: ControlKind,
        keyword_span: Span,
        children: Vec<SNode>,
    },
    Leaf {
        name: String,
        name_span: Span,
        params: Vec<SParam>,
    },
}

/// One `name = value` argument of a leaf.
#[derive(Clone, Debug, PartialEq)]
pub struct SParam {
    pub name: String,
    pub name_span: Span,
    pub value: SValue,
    pub value_span: Span,
}

/// A parameter value as written: a number literal (kept as text, so that the checker can
/// tell `2` from `2.0` and report 30-digit numbers) or a bare word such as `any`.
#[derive(Clone, Debug, PartialEq)]
pub enum SValue {
    Number(String),
    Word(String),
}

impl SNode {
    /// The span to label when this node breaks a rule: the keyword of a control node (a
    /// whole body would underline half the file), the name of a leaf.
    pub fn head_span(&self) -> Span {
        match &self.kind {
            SNodeKind::Control { keyword_span, .. } => *keyword_span,
            SNodeKind::Leaf { name_span, .. } => *name_span,
        }
    }
    pub fn children(&self) -> &[SNode] {
        match &self.kind {
            SNodeKind::Control { children, .. } => children,
            SNodeKind::Leaf { .. } => &[],
        }
    }
}
