//! The stand-ins (tests/unity-shader-standin) against a copy of Unity's own files: every function and
//! function-like macro a stand-in declares must exist in Unity's files with the same number of
//! parameters (one of its overloads' counts), so a stand-in cannot be used with another arity than
//! Unity's. Run by `cargo xtask unity-check` / `unity-shaders` for each copy named by
//! `ABTF_UNITY_BUILTIN_SHADERS` or `ABTF_UNITY_URP_PACKAGES`; the stand-ins' own helpers (names starting
//! with `STANDIN_` or `standin`) are exempt.
//!
//! Declarations are read from text, the way the files are written: `#define NAME(a, b)` and a function
//! header `type NAME(params)` at the start of a line (a body or `;` after it, on that line or the next).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Name → the parameter counts it is declared with, in every file with one of `extensions` in `dir`
/// (and its subfolders when `recursive`).
pub fn declarations(
    dir: &Path,
    recursive: bool,
    extensions: &[&str],
) -> Result<BTreeMap<String, BTreeSet<usize>>, String> {
    let mut out: BTreeMap<String, BTreeSet<usize>> = BTreeMap::new();
    let mut todo = vec![dir.to_owned()];
    while let Some(d) = todo.pop() {
        let entries = std::fs::read_dir(&d).map_err(|e| format!("{}: {e}", d.display()))?;
        for entry in entries {
            let path = entry.map_err(|e| e.to_string())?.path();
            if path.is_dir() {
                if recursive {
                    todo.push(path);
                }
            } else if path
                .extension()
                .is_some_and(|x| extensions.iter().any(|e| x == *e))
            {
                // Unity's files are not all UTF-8 (comments): read them lossily.
                let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
                for (name, arity) in declared_in(&String::from_utf8_lossy(&bytes)) {
                    out.entry(name).or_default().insert(arity);
                }
            }
        }
    }
    Ok(out)
}

/// The (name, parameter count) of each declaration in `text`; a function with default arguments
/// (`bool doNormalize = true`) once for each count it can be called with.
fn declared_in(text: &str) -> Vec<(String, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let l = line.trim_start();
        if let Some(rest) = l.strip_prefix('#') {
            let rest = rest.trim_start();
            if let Some(def) = rest.strip_prefix("define") {
                let def = def.trim_start();
                let name: String = def
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                // Function-like only when '(' follows the name at once.
                if let Some(params) = def[name.len()..].strip_prefix('(') {
                    if let Some(end) = params.find(')') {
                        out.push((name, count(&params[..end])));
                    }
                }
            }
            continue;
        }
        if line.starts_with(char::is_whitespace)
            || l.starts_with("//")
            || l.starts_with('*')
            || l.starts_with("/*")
        {
            continue; // functions are declared at the start of a line; comments are not code
        }
        let l = l.split("//").next().unwrap_or("");
        // A header whose parameters run over several lines (HDRP's style): joined up to its `)`.
        let mut joined = l.to_owned();
        let mut last = i;
        let open = |t: &str| t.matches('(').count() as i32 - t.matches(')').count() as i32;
        while open(&joined) > 0 && last + 1 < lines.len() && last < i + 12 {
            last += 1;
            joined.push(' ');
            joined.push_str(lines[last].split("//").next().unwrap_or("").trim());
        }
        let l = joined.as_str();
        if let Some((name, params)) = function_header(l) {
            let next = lines[last + 1..]
                .iter()
                .map(|n| n.trim())
                .find(|n| !n.is_empty())
                .unwrap_or("");
            let tail = l.rsplit(')').next().unwrap_or("").trim();
            let body = tail.starts_with('{') || tail.starts_with(';') || tail.starts_with(':');
            if body || (tail.is_empty() && next.starts_with('{')) {
                let all = count(params);
                let defaults = params.split(',').filter(|p| p.contains('=')).count();
                for n in all - defaults.min(all)..=all {
                    out.push((name.clone(), n));
                }
            }
        }
    }
    out
}

/// `type NAME(params)` → (NAME, params) for a line that is one function header.
fn function_header(l: &str) -> Option<(String, &str)> {
    let open = l.find('(')?;
    let close = l.rfind(')')?;
    if close < open {
        return None;
    }
    let head = l[..open].trim_end();
    let mut words = head.split_whitespace().rev();
    let name = words.next()?;
    let ty = words.next()?;
    let keyword = |w: &str| {
        matches!(
            w,
            "return" | "if" | "else" | "for" | "while" | "switch" | "do" | "define" | "case"
        )
    };
    let ident = |w: &str| {
        w.chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && w.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '<' || c == '>')
    };
    if keyword(name) || keyword(ty) || !ident(name) || !ident(ty) || name.contains('<') {
        return None;
    }
    let params = &l[open + 1..close];
    // A call or an expression, not a parameter list: parameters have a type and a name.
    if params.contains('(') {
        return None;
    }
    Some((name.to_owned(), params))
}

/// The number of comma-separated, non-empty entries (`void` alone is none).
fn count(params: &str) -> usize {
    let p = params.trim();
    if p.is_empty() || p == "void" {
        return 0;
    }
    let mut depth = 0i32;
    let mut n = 1;
    for c in p.chars() {
        match c {
            '<' | '[' => depth += 1,
            '>' | ']' => depth -= 1,
            ',' if depth == 0 => n += 1,
            _ => {}
        }
    }
    n
}

/// Every stand-in declaration in `standin` against `unity` (what Unity's files declare): returns how
/// many were compared, or the ones Unity declares with other parameter counts or not at all.
pub fn compare(
    what: &str,
    standin: &BTreeMap<String, BTreeSet<usize>>,
    unity: &BTreeMap<String, BTreeSet<usize>>,
) -> Result<usize, String> {
    let mut problems = Vec::new();
    let mut compared = 0;
    for (name, arities) in standin {
        if name.starts_with("STANDIN_") || name.starts_with("standin") {
            continue;
        }
        match unity.get(name) {
            None => problems.push(format!("{name}: not declared in {what}")),
            Some(theirs) => {
                compared += 1;
                for a in arities {
                    if !theirs.contains(a) {
                        problems.push(format!(
                            "{name}: the stand-in takes {a} parameter(s), {what} {theirs:?}"
                        ));
                    }
                }
            }
        }
    }
    if problems.is_empty() {
        Ok(compared)
    } else {
        Err(format!(
            "the stand-ins differ from {what}:\n  {}",
            problems.join("\n  ")
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const UNITY: &str = "\
#define TRANSFER_SHADOW(a) a._ShadowCoord = 0;
#define UNITY_PI 3.14
half3 DecodeLightmap( fixed4 color, half4 decodeInstructions)
{
    return color.rgb;
}
inline half3 DecodeLightmap( fixed4 color )
{
    return color.rgb;
}
float4 Helper(float2 uv) { return uv.xyxy; }
float3 TransformNormal(float3 n, bool doNormalize = true)
{
    return n;
}
    float notAHeader(int x) { return x; }
void PostInitBuiltinData(   float3 V, PositionInputs posInput, SurfaceData surfaceData,
                            inout BuiltinData builtinData)
{
}
";

    #[test]
    fn macros_and_function_headers_are_read_with_their_parameter_counts() {
        let got = declared_in(UNITY);
        assert!(got.contains(&("TRANSFER_SHADOW".into(), 1)));
        assert!(got.contains(&("DecodeLightmap".into(), 2)));
        assert!(got.contains(&("DecodeLightmap".into(), 1)));
        assert!(got.contains(&("Helper".into(), 1)));
        // Parameters over two lines (HDRP's style).
        assert!(got.contains(&("PostInitBuiltinData".into(), 4)));
        // A default argument: callable with one or two.
        assert!(got.contains(&("TransformNormal".into(), 1)));
        assert!(got.contains(&("TransformNormal".into(), 2)));
        assert!(!got
            .iter()
            .any(|(n, _)| n == "UNITY_PI" || n == "notAHeader"));
        assert_eq!(count("Texture2D<float4> t, SamplerState s"), 2);
        assert_eq!(count(" void "), 0);
    }

    #[test]
    fn a_stand_in_with_another_arity_or_an_unknown_name_fails() {
        let mut unity: BTreeMap<String, BTreeSet<usize>> = BTreeMap::new();
        for (n, a) in declared_in(UNITY) {
            unity.entry(n).or_default().insert(a);
        }
        let standin = |text: &str| {
            let mut m: BTreeMap<String, BTreeSet<usize>> = BTreeMap::new();
            for (n, a) in declared_in(text) {
                m.entry(n).or_default().insert(a);
            }
            m
        };
        let good = standin("half3 DecodeLightmap(fixed4 color)\n{\n}\n#define STANDIN_X(a, b) a\n");
        assert_eq!(compare("Unity", &good, &unity), Ok(1));
        let arity = standin("#define TRANSFER_SHADOW(a, b) a\n");
        let e = compare("Unity", &arity, &unity).unwrap_err();
        assert!(
            e.contains("TRANSFER_SHADOW") && e.contains("2 parameter"),
            "{e}"
        );
        let unknown = standin("float Made_Up(float x) { return x; }\n");
        assert!(compare("Unity", &unknown, &unity)
            .unwrap_err()
            .contains("Made_Up"));
    }
}
