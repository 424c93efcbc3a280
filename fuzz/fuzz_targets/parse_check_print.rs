//! parse → check → print on arbitrary bytes. Nothing may panic; a tree that checks must
//! print to a text that checks to the same tree, and printing (with comments) must be a
//! fixed point.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(src) = std::str::from_utf8(data) else {
        return;
    };
    let _ = bt_grammar::parse_strict(src);
    let Ok(syntax) = bt_grammar::parse(src) else {
        return;
    };
    let (tree, problems) = bt_grammar::check(&syntax);
    for p in &problems {
        assert!(p.span.start <= p.span.end && p.span.end <= src.len());
    }
    let Some(tree) = tree else {
        return;
    };
    let text = bt_grammar::print_with_comments(&tree, &bt_grammar::comments(src));
    let back = match bt_grammar::parse_and_check(&text) {
        Ok(t) => t,
        Err(p) => panic!("printed text does not check: {text:?}: {p:?}"),
    };
    assert!(back.same(&tree), "{text:?}");
    assert_eq!(
        bt_grammar::print_with_comments(&back, &bt_grammar::comments(&text)),
        text
    );
});
