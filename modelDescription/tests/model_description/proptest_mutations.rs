//! Property: damaging a valid file anywhere (deleting, duplicating or replacing a range,
//! inserting markup) never crashes the reader, and every rejection names a position or a
//! variable/element — the reader's checks, not an anonymous deserializer failure.

use crate::common;

use model_description::{Error, ModelDescription};
use proptest::prelude::*;

/// Fragments that are likely to produce near-valid XML when inserted.
const SNIPPETS: &[&str] = &[
    "<",
    ">",
    "/>",
    "\"",
    "=",
    " ",
    "&amp;",
    "&#10;",
    "&bogus;",
    "<!-- c -->",
    "<![CDATA[x]]>",
    "<![CDATA[ ]]>",
    "<?pi x?>",
    "<Real/>",
    "<Integer start=\"1\"/>",
    "<Annotations/>",
    "<Unknown index=\"1\"/>",
    "<DisplayUnit name=\"d\"/>",
    "<BaseUnit/>",
    " start=\"1\"",
    " min=\"\u{a0}1\"",
    " valueReference=\" 7 \"",
    " causality=\" input\"",
    " initial=\"exact\"",
    "<ScalarVariable name=\"n\" valueReference=\"9\"><Real/></ScalarVariable>",
    "\u{c}",
    "\u{0}",
];

#[derive(Debug, Clone)]
enum Mutation {
    Delete(usize, usize),
    Duplicate(usize, usize),
    Insert(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1..40usize).prop_map(|(at, len)| Mutation::Delete(at, len)),
        (any::<usize>(), 1..80usize).prop_map(|(at, len)| Mutation::Duplicate(at, len)),
        (any::<usize>(), 0..SNIPPETS.len()).prop_map(|(at, s)| Mutation::Insert(at, s)),
    ]
}

/// The nearest char boundary at or below `at` (modulo the length).
fn boundary(text: &str, at: usize) -> usize {
    let mut at = at % (text.len() + 1);
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

fn apply(xml: &str, mutation: &Mutation) -> String {
    match *mutation {
        Mutation::Delete(at, len) => {
            let start = boundary(xml, at);
            let end = boundary(xml, (start + len).min(xml.len()));
            format!("{}{}", &xml[..start], &xml[end.max(start)..])
        }
        Mutation::Duplicate(at, len) => {
            let start = boundary(xml, at);
            let end = boundary(xml, (start + len).min(xml.len())).max(start);
            format!("{}{}", &xml[..end], &xml[start..])
        }
        Mutation::Insert(at, snippet) => {
            let at = boundary(xml, at);
            format!("{}{}{}", &xml[..at], SNIPPETS[snippet], &xml[at..])
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn damaged_files_give_located_errors(mutations in proptest::collection::vec(mutation(), 1..4)) {
        let mut xml = common::arm().to_xml().unwrap();
        for m in &mutations {
            xml = apply(&xml, m);
        }
        match ModelDescription::parse(&xml) {
            Ok(md) => {
                // Accepted damage (e.g. an inserted comment) must still be a valid description.
                prop_assert_eq!(md.validate(), Ok(()));
            }
            Err(err) => {
                let text = err.to_string();
                prop_assert!(!text.contains("cannot read the model description"), "{}\n{}", text, xml);
                let located = match &err {
                    Error::Syntax { position, .. } | Error::Schema { position, .. } => position.line >= 1,
                    Error::Variable { name: _, index, .. } => *index >= 1,
                    Error::Model { element, .. } => !element.is_empty(),
                    Error::Write(_) => false,
                };
                prop_assert!(located, "{}", text);
            }
        }
    }
}
