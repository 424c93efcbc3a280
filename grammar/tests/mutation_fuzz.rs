//! A bounded, deterministic mutation fuzzer that runs in CI (the open-ended one is the
//! cargo-fuzz target in `fuzz/`). Valid texts (random trees, printed tidily and untidily)
//! are mutated byte-wise; every mutant goes through parse → check → print. Nothing may
//! panic; a rejected mutant must get a syntax message in words (never the fallback
//! translation of pest's error, which would mean the diagnoser and the grammar disagree);
//! an accepted one must round-trip.

use bt_grammar::random::random_tree;
use bt_grammar::{comments, parse, parse_and_check, print, print_one_line, print_with_comments};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const ALPHABET: &[u8] = b"{}()=,*/\n \t.-+e0123456789_asx\0\xff";

fn mutate(src: &[u8], rng: &mut ChaCha8Rng) -> Vec<u8> {
    let mut b = src.to_vec();
    for _ in 0..rng.random_range(1..=4) {
        let at = if b.is_empty() {
            0
        } else {
            rng.random_range(0..b.len())
        };
        match rng.random_range(0..5) {
            0 if !b.is_empty() => {
                b.remove(at);
            }
            1 => b.insert(at, ALPHABET[rng.random_range(0..ALPHABET.len())]),
            2 if !b.is_empty() => b[at] = ALPHABET[rng.random_range(0..ALPHABET.len())],
            3 if !b.is_empty() => {
                let end = (at + rng.random_range(1..20)).min(b.len());
                let piece = b[at..end].to_vec();
                let to = rng.random_range(0..=b.len());
                b.splice(to..to, piece);
            }
            _ if !b.is_empty() => {
                let end = (at + rng.random_range(1..20)).min(b.len());
                b.drain(at..end);
            }
            _ => {}
        }
    }
    b
}

#[test]
fn mutants_never_panic_and_get_worded_errors() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let (mut accepted, mut syntax, mut checked) = (0, 0, 0);
    for i in 0..4_000 {
        let t = random_tree(&mut rng);
        let base = if i % 2 == 0 {
            print(&t)
        } else {
            print_one_line(&t)
        };
        for _ in 0..10 {
            let bytes = mutate(base.as_bytes(), &mut rng);
            let Ok(src) = String::from_utf8(bytes) else {
                continue;
            };
            match parse(&src) {
                Err(p) => {
                    syntax += 1;
                    assert!(
                        !p.notes.iter().any(|n| n.contains("grammar directly")),
                        "the diagnoser accepts {src:?}, pest does not: {}",
                        p.message
                    );
                    assert!(!p.message.contains("Rule"), "{}", p.message);
                    assert!(p.span.start <= src.len() && p.span.end <= src.len());
                }
                Ok(_) => match parse_and_check(&src) {
                    Err(ps) => {
                        checked += 1;
                        assert!(!ps.is_empty());
                        for p in ps {
                            assert!(p.span.end <= src.len(), "{src:?}: {p:?}");
                        }
                    }
                    Ok(tree) => {
                        accepted += 1;
                        let text = print_with_comments(&tree, &comments(&src));
                        let back = parse_and_check(&text).expect("formatted text checks");
                        assert!(back.same(&tree), "{src:?}");
                        assert_eq!(print_with_comments(&back, &comments(&text)), text);
                    }
                },
            }
        }
    }
    eprintln!("mutants: {accepted} accepted, {syntax} syntax errors, {checked} check errors");
    // The mix shows the fuzzer reaches all three outcomes.
    assert!(
        accepted > 1000 && syntax > 1000 && checked > 1000,
        "{accepted} {syntax} {checked}"
    );
}
