//! A cheap scan of an XML text's element nesting, run before urdf-rs
//! parses it: urdf-rs (through RustyXML and serde-xml-rs) recurses once per
//! nested element, so 20,000 nested elements overflow the stack and abort
//! the process.

/// Deepest element nesting accepted in a URDF: a URDF nests
/// `robot > link > visual > geometry > mesh`, five deep, and extensions
/// (`<gazebo>` plugins) a few more; 100 leaves room for any of them and
/// is far below the depth (thousands) at which the parser's recursion
/// overflows a thread's stack.
pub const MAX_URDF_DEPTH: usize = 100;

/// The line (from 1) of the first element nested deeper than `max` in
/// `text`, if there is one. Comments, CDATA sections, processing
/// instructions and declarations are skipped, quoted attribute values may
/// hold `>`; a construct left open ends the scan (the parser reports it).
pub fn first_too_deep(text: &str, max: usize) -> Option<usize> {
    let bytes = text.as_bytes();
    let mut depth = 0usize;
    let mut i = 0;
    let skip_to = |from: usize, end: &str| text[from..].find(end).map(|at| from + at + end.len());
    while let Some(at) = text[i..].find('<') {
        let start = i + at;
        let rest = &text[start..];
        let next = if rest.starts_with("<!--") {
            skip_to(start, "-->")
        } else if rest.starts_with("<![CDATA[") {
            skip_to(start, "]]>")
        } else if rest.starts_with("<?") {
            skip_to(start, "?>")
        } else if rest.starts_with("<!") {
            skip_to(start, ">")
        } else {
            let end = tag_end(bytes, start)?;
            if rest.starts_with("</") {
                depth = depth.saturating_sub(1);
            } else if bytes[end - 2] != b'/' {
                depth += 1;
                if depth > max {
                    return Some(text[..start].matches('\n').count() + 1);
                }
            }
            Some(end)
        };
        i = next?;
    }
    None
}

/// The index just past the `>` closing the tag that opens at `start`,
/// skipping quoted attribute values.
fn tag_end(bytes: &[u8], start: usize) -> Option<usize> {
    let mut quote = None;
    for (k, &b) in bytes.iter().enumerate().skip(start + 1) {
        match quote {
            Some(q) if b == q => quote = None,
            Some(_) => {}
            None if b == b'"' || b == b'\'' => quote = Some(b),
            None if b == b'>' => return Some(k + 1),
            None => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nested(n: usize) -> String {
        format!("<robot>\n{}{}</robot>", "<a>".repeat(n), "</a>".repeat(n))
    }

    #[test]
    fn depth_beyond_the_bound_is_found_at_its_line() {
        assert_eq!(
            first_too_deep(&nested(MAX_URDF_DEPTH - 1), MAX_URDF_DEPTH),
            None
        );
        assert_eq!(
            first_too_deep(&nested(MAX_URDF_DEPTH), MAX_URDF_DEPTH),
            Some(2)
        );
        assert_eq!(first_too_deep(&nested(20_000), MAX_URDF_DEPTH), Some(2));
    }

    #[test]
    fn siblings_self_closing_tags_comments_and_quotes_do_not_nest() {
        let siblings = format!("<robot>{}</robot>", "<link name='a'/><b></b>".repeat(500));
        assert_eq!(first_too_deep(&siblings, 2), None);
        let hidden = format!(
            "<?xml version=\"1.0\"?><!-- {} --><robot a=\"<x>\"><![CDATA[<c><c>]]></robot>",
            "<a>".repeat(50)
        );
        assert_eq!(first_too_deep(&hidden, 1), None);
        assert_eq!(first_too_deep("<robot><a><b/></a></robot>", 1), Some(1));
    }

    #[test]
    fn the_built_in_arm_passes() {
        assert_eq!(
            first_too_deep(crate::builtins::ARM_URDF, MAX_URDF_DEPTH),
            None
        );
    }
}
