//! The parts of an SRDF (MoveIt's Semantic Robot Description Format) the engine reads: the
//! link pairs `<disable_collisions link1=".." link2=".." reason=".."/>` allows to touch.

use crate::error::{Error, Result};
use crate::limits::MAX_URDF_NODES;

/// The (link1, link2) names of every `<disable_collisions>` of `xml`. DTDs are refused and the
/// document is capped at `MAX_URDF_NODES` nodes, as for a URDF.
pub fn disabled_pairs(xml: &str) -> Result<Vec<(String, String)>> {
    let options =
        roxmltree::ParsingOptions { allow_dtd: false, nodes_limit: MAX_URDF_NODES, ..Default::default() };
    let doc = roxmltree::Document::parse_with_options(xml, options).map_err(|e| {
        Error::model("srdf", "the document", format!("not a well-formed SRDF without DTD: {e}"))
    })?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(Error::model(
            "srdf",
            format!("<{}>", root.tag_name().name()),
            "the root element must be <robot>",
        ));
    }
    root.children()
        .filter(|n| n.has_tag_name("disable_collisions"))
        .map(|n| {
            let name = |a: &str| {
                n.attribute(a).map(str::to_string).ok_or_else(|| {
                    let line = doc.text_pos_at(n.range().start).row;
                    Error::model(format!("srdf.disable_collisions.{a}"), format!("line {line}"), "missing")
                })
            };
            Ok((name("link1")?, name("link2")?))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_are_read_and_a_dtd_is_refused() {
        let xml = r#"<robot name="r"><disable_collisions link1="a" link2="b" reason="Adjacent"/>
            <group name="arm"/><disable_collisions link1="a" link2="c" reason="Never"/></robot>"#;
        let pairs = disabled_pairs(xml).expect("a valid SRDF");
        assert_eq!(pairs, vec![("a".into(), "b".into()), ("a".into(), "c".into())]);
        let dtd = r#"<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY x "y">]><robot name="r"/>"#;
        assert!(disabled_pairs(dtd).is_err());
        assert!(disabled_pairs(r#"<robot><disable_collisions link1="a"/></robot>"#).is_err());
    }
}
