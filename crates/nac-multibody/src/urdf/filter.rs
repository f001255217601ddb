//! The tolerant half of the loader: before urdf-rs sees the text, every
//! element that cannot affect the dynamics is cut out, whatever it holds
//! (a `<texture/>` without `filename`, a `<gazebo>` block of plugin
//! settings, a `<transmission>`...), so that nothing in it can stop a load.
//!
//! Each element is replaced by the newlines it spanned, so the line numbers
//! of the parser's messages still point into the user's file.

use quick_xml::events::Event;
use quick_xml::name::QName;
use std::collections::BTreeMap;
use std::ops::Range;

/// Elements with no effect on the dynamics, dropped wherever they appear:
/// geometry and appearance, simulator and hardware settings, and the joint
/// fields nothing here uses (`safety_controller`, `calibration`).
pub const IGNORED_ELEMENTS: [&str; 10] = [
    "visual",
    "collision",
    "material",
    "texture",
    "gazebo",
    "transmission",
    "sensor",
    "ros2_control",
    "safety_controller",
    "calibration",
];

/// The text with the ignored elements cut out, and how many of each were cut.
#[derive(Debug)]
pub(crate) struct Filtered {
    pub(crate) text: String,
    pub(crate) dropped: BTreeMap<String, usize>,
}

/// A malformed document: the 1-based line of the problem and the message.
#[derive(Debug)]
pub(crate) struct XmlError {
    pub(crate) line: usize,
    pub(crate) message: String,
}

fn line_of(text: &str, byte: usize) -> usize {
    1 + text.as_bytes()[..byte.min(text.len())].iter().filter(|&&b| b == b'\n').count()
}

fn ignored(local_name: &[u8]) -> Option<&'static str> {
    IGNORED_ELEMENTS.iter().copied().find(|n| n.as_bytes() == local_name)
}

/// Cuts the [`IGNORED_ELEMENTS`] out of a URDF document.
pub(crate) fn strip_ignored(text: &str) -> Result<Filtered, XmlError> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut spans: Vec<Range<usize>> = Vec::new();
    let mut dropped: BTreeMap<String, usize> = BTreeMap::new();
    let error = |reader: &quick_xml::Reader<&[u8]>, e: quick_xml::Error| XmlError {
        line: line_of(text, reader.error_position() as usize),
        message: e.to_string(),
    };
    loop {
        let start = reader.buffer_position() as usize;
        match reader.read_event() {
            Ok(Event::Start(e)) => {
                if let Some(name) = ignored(e.local_name().as_ref()) {
                    let qname = e.name().as_ref().to_vec();
                    reader.read_to_end(QName(&qname)).map_err(|err| error(&reader, err))?;
                    spans.push(start..reader.buffer_position() as usize);
                    *dropped.entry(name.to_string()).or_default() += 1;
                }
            }
            Ok(Event::Empty(e)) => {
                if let Some(name) = ignored(e.local_name().as_ref()) {
                    spans.push(start..reader.buffer_position() as usize);
                    *dropped.entry(name.to_string()).or_default() += 1;
                }
            }
            Ok(Event::Eof) => break,
            Ok(_) => {}
            Err(e) => return Err(error(&reader, e)),
        }
    }
    let mut out = String::with_capacity(text.len());
    let mut at = 0;
    for span in spans {
        out.push_str(&text[at..span.start]);
        out.extend(text[span.clone()].chars().filter(|&c| c == '\n'));
        at = span.end;
    }
    out.push_str(&text[at..]);
    Ok(Filtered { text: out, dropped })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ignored_elements_are_cut_and_lines_kept() {
        let text = "<robot name=\"r\">\n<material name=\"m\">\n  <texture/>\n</material>\n<link name=\"a\">\n<visual><geometry><box size=\"1 1 1\"/></geometry></visual>\n</link>\n<gazebo/>\n</robot>\n";
        let f = strip_ignored(text).unwrap();
        assert_eq!(f.text.lines().count(), text.lines().count());
        assert!(!f.text.contains("material") && !f.text.contains("visual") && !f.text.contains("gazebo"), "{}", f.text);
        assert!(f.text.contains("<link name=\"a\">"));
        assert_eq!(f.dropped.get("material"), Some(&1));
        assert_eq!(f.dropped.get("visual"), Some(&1));
        assert_eq!(f.dropped.get("gazebo"), Some(&1));
        // <texture> was inside <material>: cut with it, not counted on its own.
        assert_eq!(f.dropped.get("texture"), None);
        // The `<link>` stays on its line.
        let line = f.text.lines().position(|l| l.contains("<link")).unwrap();
        assert_eq!(line, text.lines().position(|l| l.contains("<link")).unwrap());
    }

    #[test]
    fn malformed_xml_names_the_line() {
        let e = strip_ignored("<robot>\n<link name=\"a\">\n</robot>\n").unwrap_err();
        assert_eq!(e.line, 3, "{e:?}");
    }
}
