//! The replay page: one HTML file from the template
//! (`assets/replay/replay.html`) with the vendored three.js turned into plain
//! scripts and the run's [`ReplayData`] embedded as JSON.

use std::path::Path;

use super::{DATA_ELEMENT_ID, REPLAY_FORMAT, ReplayData, ReplayError, ReplayFrame, ReplayScene};

/// The vendored three.js: its minified module build and the orbit-controls add-on.
const THREE_JS: &str =
    include_str!("../../../assets/replay/vendor/three-0.170.0/three.module.min.js");
const ORBIT_CONTROLS_JS: &str =
    include_str!("../../../assets/replay/vendor/three-0.170.0/OrbitControls.js");
/// The page: HTML, CSS and the viewer's script, with placeholders.
const TEMPLATE: &str = include_str!("../../../assets/replay/replay.html");

/// How every page [`html`] writes begins: the template's first line and
/// the opening of its comment, `<!DOCTYPE html>` then `<!-- dynimp replay:`.
fn page_signature() -> &'static str {
    let end = TEMPLATE
        .find("dynimp replay:")
        .map_or(0, |i| i + "dynimp replay:".len());
    &TEMPLATE[..end]
}

/// Checks that `page` may be (re)written: nothing is there, or a replay
/// page that dynimp wrote (it begins with [`page_signature`]).
pub fn check_page_replaceable(page: &Path) -> Result<(), ReplayError> {
    use std::io::Read;
    if !page.exists() {
        return Ok(());
    }
    let signature = page_signature().as_bytes();
    let mut head = Vec::with_capacity(signature.len());
    let ours = page.is_file()
        && std::fs::File::open(page)
            .and_then(|f| f.take(signature.len() as u64).read_to_end(&mut head))
            .is_ok()
        && !signature.is_empty()
        && head == signature;
    if ours {
        Ok(())
    } else {
        Err(ReplayError::NotOurs(page.display().to_string()))
    }
}

/// three.js's minified module build as a plain script: its closing
/// `export{a as B,...}` becomes `const THREE=(()=>{...;return{B:a,...}})();`.
fn three_as_script(src: &str) -> Result<String, ReplayError> {
    let start = src.rfind("export{").ok_or(ReplayError::Vendor(
        "no closing export{...} in three.module.min.js",
    ))?;
    let list = src[start + "export{".len()..]
        .trim_end()
        .strip_suffix("};")
        .ok_or(ReplayError::Vendor(
            "three.module.min.js does not end in export{...};",
        ))?;
    let body = &src[..start];
    if body.contains("import{") || body.contains("from\"./") {
        return Err(ReplayError::Vendor(
            "three.module.min.js imports other modules",
        ));
    }
    let mut entries = Vec::new();
    for item in list.split(',') {
        let item = item.trim();
        let (local, exported) = item.split_once(" as ").unwrap_or((item, item));
        entries.push(format!("{}:{}", exported.trim(), local.trim()));
    }
    Ok(format!(
        "const THREE=(()=>{{{body}\nreturn{{{}}};}})();",
        entries.join(",")
    ))
}

/// The orbit-controls add-on as a plain script: its `import {...} from 'three'`
/// reads the names from `THREE`, its `export { OrbitControls }` is dropped.
fn orbit_controls_as_script(src: &str) -> Result<String, ReplayError> {
    let start = src
        .find("import {")
        .ok_or(ReplayError::Vendor("no import in OrbitControls.js"))?;
    let end_marker = "} from 'three';";
    let end = src.find(end_marker).ok_or(ReplayError::Vendor(
        "OrbitControls.js does not import from 'three'",
    ))?;
    let names = &src[start + "import {".len()..end];
    let rest = &src[end + end_marker.len()..];
    let export = "export { OrbitControls };";
    if !rest.contains(export) {
        return Err(ReplayError::Vendor(
            "OrbitControls.js does not export OrbitControls",
        ));
    }
    let rest = rest.replace(export, "");
    Ok(format!(
        "const {{ OrbitControls }} = (() => {{\nconst {{{names}}} = THREE;\n{rest}\nreturn {{ OrbitControls }};\n}})();"
    ))
}

/// The data as JSON safe inside a `<script>` element (`</` is written `<\/`).
/// The data as JSON to sit inside a `<script>` element: `<`, `>` and `&`
/// (which JSON has only inside strings) are written as `\u003c`, `\u003e`
/// and `\u0026`, so that no text in a name or description (`</script>`,
/// `<!--`) can end the element or change how the page parses it.
fn data_json(data: &ReplayData) -> String {
    serde_json::to_string(data)
        .expect("replay data serialise")
        .replace('<', "\\u003c")
        .replace('>', "\\u003e")
        .replace('&', "\\u0026")
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The page for `scene` and `frames`.
pub fn html(scene: &ReplayScene, frames: &[ReplayFrame]) -> Result<String, ReplayError> {
    let data = ReplayData {
        format: REPLAY_FORMAT.into(),
        scene: scene.clone(),
        frames: frames.to_vec(),
    };
    let three = three_as_script(THREE_JS)?;
    let orbit = orbit_controls_as_script(ORBIT_CONTROLS_JS)?;
    // Placeholders are replaced in one pass from the template's side, so
    // nothing in the library or the data is ever taken for one.
    let mut out = String::with_capacity(three.len() + orbit.len() + TEMPLATE.len() + (1 << 16));
    let mut rest = TEMPLATE;
    while let Some(i) = rest.find("@@") {
        out.push_str(&rest[..i]);
        let after = &rest[i + 2..];
        let j = after.find("@@").ok_or(ReplayError::Vendor(
            "unclosed @@ placeholder in replay.html",
        ))?;
        match &after[..j] {
            "TITLE" => out.push_str(&html_escape(&format!("dynimp replay: {}", scene.scenario))),
            "THREE" => out.push_str(&three),
            "ORBIT_CONTROLS" => out.push_str(&orbit),
            "DATA" => out.push_str(&data_json(&data)),
            _ => return Err(ReplayError::Vendor("unknown @@ placeholder in replay.html")),
        }
        rest = &after[j + 2..];
    }
    out.push_str(rest);
    Ok(out)
}

/// Writes the page for `scene` and `frames` to `path`.
pub fn write_html(path: &Path, scene: &ReplayScene, frames: &[ReplayFrame]) -> std::io::Result<()> {
    let page = html(scene, frames).map_err(std::io::Error::other)?;
    crate::report::out_dir::write_file_atomically(path, page.as_bytes())
}

/// The data embedded in a page written by [`html`].
pub fn read_html_data(page: &str) -> Result<ReplayData, ReplayError> {
    let open = format!("<script type=\"application/json\" id=\"{DATA_ELEMENT_ID}\">");
    let start = page
        .find(&open)
        .ok_or_else(|| ReplayError::Data(format!("no {open}")))?
        + open.len();
    let len = page[start..]
        .find("</script>")
        .ok_or_else(|| ReplayError::Data("the data element is not closed".into()))?;
    let data: ReplayData = serde_json::from_str(&page[start..start + len])
        .map_err(|e| ReplayError::Data(e.to_string()))?;
    if data.format != REPLAY_FORMAT {
        return Err(ReplayError::Data(format!(
            "format '{}', expected '{REPLAY_FORMAT}'",
            data.format
        )));
    }
    Ok(data)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_text_in_the_data_can_end_or_comment_out_the_script_element() {
        let scene: ReplayScene = serde_json::from_value(serde_json::json!({
            "scenario": "<!--<script>", "description": "</script><b>&amp;", "duration_s": 1.0,
            "physics_dt_s": 1e-4, "display_rate_hz": 100.0, "plane_display_size_m": 0.6, "force_ref_n": [0.0, 10.0, 0.0],
            "bodies": [], "links": [], "surfaces": [],
            "pad": {"width_m": 0.04, "length_m": 0.12, "points_tool_m": []}
        }))
        .unwrap();
        let data = ReplayData {
            format: REPLAY_FORMAT.into(),
            scene: scene.clone(),
            frames: Vec::new(),
        };
        let json = data_json(&data);
        assert!(!json.contains('<') && !json.contains('>') && !json.contains('&'));
        assert!(json.contains("\\u003c!--\\u003cscript\\u003e"), "{json}");
        let back: ReplayData = serde_json::from_str(&json).unwrap();
        assert_eq!(back.scene, scene);
    }

    #[test]
    fn the_vendored_library_becomes_plain_scripts() {
        let three = three_as_script(THREE_JS).unwrap();
        assert!(three.starts_with("const THREE=(()=>{"));
        assert!(three.contains("WebGLRenderer:"));
        let orbit = orbit_controls_as_script(ORBIT_CONTROLS_JS).unwrap();
        assert!(!orbit.contains("from 'three'"));
        assert!(!orbit.contains("export {"));
    }
}
