//! A glslang-compilable copy of Unity's SRP core + URP shader libraries (for
//! [`super::URP_PACKAGES_ENV`]).
//!
//! glslang's HLSL front end reads `half` and `min16float` (so SRP's `real`, too, where it is half) as
//! 32-bit `float`, so SRP's float/half overload pairs, distinct overloads for FXC and DXC, are
//! "function already has a body" there. [`patch_tree`] copies a tree and removes only the half member
//! of each colliding pair, leaving every other byte and every line number as they are:
//!
//! 1. Overload-generating macros (`#define X(FunctionName, …)`, SRP core Macros.hlsl's `TEMPLATE_*`):
//!    each body line `half…|min16float… FunctionName(…) … \` whose parameter types (half → float)
//!    equal those of a float line of the same macro becomes a bare `    \` continuation line.
//! 2. Top-level functions and invocations of those macros, per file: each overload is keyed by name and
//!    parameter types (half, min16float, min10float and real → float). Of two with the same key whose
//!    `#if` stacks are one a prefix of the other (the same branch, or nested inside it, such as a half
//!    overload under `#if HAS_HALF`), the one with more half in its signature (half > real > float;
//!    a tie: the later one) is blanked: its lines become empty, the first keeps a `// [glslang-patch]`
//!    comment (an invocation becomes a `// [glslang-patch] removed: …` line). Overloads in unrelated
//!    sibling branches (`#if A … #else …`) stay.
//!
//! Every change is listed in the copy's [`CHANGES_FILE`]. This is a port of a Python script that made
//! the same copies byte for byte (Unity's URP 14.0.12, 17.0.3 and 17.1.0); its pattern matching is
//! reproduced exactly (on bytes, with ASCII word characters).

use std::collections::BTreeMap;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The list of changes, at the top of the patched copy.
pub const CHANGES_FILE: &str = "GLSLANG_PATCH_CHANGES.txt";

const MODIFIERS: &[&[u8]] = &[
    b"in",
    b"out",
    b"inout",
    b"uniform",
    b"const",
    b"precise",
    b"nointerpolation",
    b"linear",
    b"centroid",
    b"noperspective",
    b"sample",
    b"static",
];
const KEYWORDS: &[&[u8]] = &[
    b"if",
    b"for",
    b"while",
    b"switch",
    b"return",
    b"else",
    b"do",
    b"struct",
    b"cbuffer",
    b"CBUFFER_START",
    b"technique",
    b"pass",
];
const HALF_TYPES: &[&[u8]] = &[b"half", b"min16float", b"min10float"];
const REAL_TYPES: &[&[u8]] = &[b"real"];

fn is_word(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

fn is_ident_start(c: u8) -> bool {
    c.is_ascii_alphabetic() || c == b'_'
}

/// Python's whitespace (`str.isspace`, regex `\s`) in ASCII.
fn is_space(c: u8) -> bool {
    matches!(c, b' ' | b'\t' | b'\n' | b'\r' | 0x0b | 0x0c | 0x1c..=0x1f)
}

fn skip(s: &[u8], mut i: usize, f: impl Fn(u8) -> bool) -> usize {
    while i < s.len() && f(s[i]) {
        i += 1;
    }
    i
}

/// No word character at `k` (regex `\b` after a word character).
fn word_ends(s: &[u8], k: usize) -> bool {
    s.get(k).is_none_or(|&c| !is_word(c))
}

fn lstrip(s: &[u8]) -> &[u8] {
    &s[skip(s, 0, is_space)..]
}

fn rstrip(s: &[u8]) -> &[u8] {
    let end = s.iter().rposition(|&c| !is_space(c)).map_or(0, |p| p + 1);
    &s[..end]
}

fn strip(s: &[u8]) -> &[u8] {
    rstrip(lstrip(s))
}

/// Python's `str.split()`.
fn split_ws(s: &[u8]) -> Vec<&[u8]> {
    s.split(|&c| is_space(c))
        .filter(|w| !w.is_empty())
        .collect()
}

fn text(s: &[u8]) -> String {
    String::from_utf8_lossy(s).into_owned()
}

/// A `\b(base)([1-4](x[1-4])?)?\b` match at `i`: (end of the base name, end of the match).
fn type_word_at(t: &[u8], i: usize, bases: &[&[u8]]) -> Option<(usize, usize)> {
    if i > 0 && is_word(t[i - 1]) {
        return None;
    }
    let base = bases.iter().find(|b| t[i..].starts_with(b))?;
    let j = i + base.len();
    let digit = |k: usize| t.get(k).is_some_and(|c| (b'1'..=b'4').contains(c));
    let mut ends = Vec::with_capacity(3);
    if digit(j) {
        if t.get(j + 1) == Some(&b'x') && digit(j + 2) {
            ends.push(j + 3);
        }
        ends.push(j + 1);
    }
    ends.push(j);
    ends.into_iter().find(|&e| word_ends(t, e)).map(|e| (j, e))
}

/// Every `bases` type name (with its vector / matrix suffix) → `float` (with the same suffix).
fn to_float(t: &[u8], bases: &[&[u8]]) -> Vec<u8> {
    let mut out = Vec::with_capacity(t.len());
    let mut i = 0;
    while i < t.len() {
        if let Some((j, e)) = type_word_at(t, i, bases) {
            out.extend_from_slice(b"float");
            out.extend_from_slice(&t[j..e]);
            i = e;
        } else {
            out.push(t[i]);
            i += 1;
        }
    }
    out
}

fn has_type(t: &[u8], bases: &[&[u8]]) -> bool {
    (0..t.len()).any(|i| type_word_at(t, i, bases).is_some())
}

/// A type as glslang sees it: half, min16float, min10float and real are float.
fn norm_type(t: &[u8]) -> Vec<u8> {
    to_float(&to_float(t, HALF_TYPES), REAL_TYPES)
}

/// 2: names a half type, 1: real, 0: neither.
fn halfness(sig: &[u8]) -> u8 {
    if has_type(sig, HALF_TYPES) {
        2
    } else if has_type(sig, REAL_TYPES) {
        1
    } else {
        0
    }
}

/// Comments become spaces (newlines kept), so offsets and line numbers stay; strings are kept.
fn strip_comments(t: &[u8]) -> Vec<u8> {
    let n = t.len();
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if t[i..].starts_with(b"//") {
            let j = t[i..].iter().position(|&c| c == b'\n').map_or(n, |p| i + p);
            out.resize(out.len() + (j - i), b' ');
            i = j;
        } else if t[i..].starts_with(b"/*") {
            let j = t[i + 2..]
                .windows(2)
                .position(|w| w == b"*/")
                .map_or(n, |p| i + 2 + p + 2);
            out.extend(t[i..j].iter().map(|&c| if c == b'\n' { c } else { b' ' }));
            i = j;
        } else if t[i] == b'"' {
            let mut j = i + 1;
            while j < n && t[j] != b'"' && t[j] != b'\n' {
                j += if t[j] == b'\\' { 2 } else { 1 };
            }
            out.extend_from_slice(&t[i..(j + 1).min(n)]);
            i = j + 1;
        } else {
            out.push(t[i]);
            i += 1;
        }
    }
    out
}

/// A parameter list split at its top-level commas (`()`, `<>` and `[]` nest).
fn split_params(p: &[u8]) -> Vec<&[u8]> {
    let p = strip(p);
    if p.is_empty() || p == b"void" {
        return Vec::new();
    }
    let mut parts = Vec::new();
    let (mut depth, mut start) = (0i32, 0);
    for (i, &c) in p.iter().enumerate() {
        if b"(<[".contains(&c) {
            depth += 1;
        } else if b")>]".contains(&c) {
            depth -= 1;
        }
        if c == b',' && depth == 0 {
            parts.push(&p[start..i]);
            start = i + 1;
        }
    }
    parts.push(&p[start..]);
    parts
}

/// Identifiers (`[A-Za-z_]\w*`); with `templates`, a following `<…>` belongs to one, and `[…]`
/// groups are tokens too.
fn tokens(s: &[u8], templates: bool) -> Vec<&[u8]> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < s.len() {
        if is_ident_start(s[i]) {
            let start = i;
            i = skip(s, i + 1, is_word);
            if templates && s.get(i) == Some(&b'<') {
                if let Some(p) = s[i + 1..].iter().position(|&c| c == b'>') {
                    i += p + 2;
                }
            }
            out.push(&s[start..i]);
        } else if templates && s[i] == b'[' {
            match s[i + 1..].iter().position(|&c| c == b']') {
                Some(p) => {
                    out.push(&s[i..i + p + 2]);
                    i += p + 2;
                }
                None => i += 1,
            }
        } else {
            i += 1;
        }
    }
    out
}

fn before_default(param: &[u8]) -> &[u8] {
    param.split(|&c| c == b'=').next().unwrap_or(param)
}

/// A function parameter's type as glslang sees it, with its array suffix (no name, modifiers,
/// semantic or default).
fn param_key(param: &[u8]) -> Vec<u8> {
    let mut param = before_default(param);
    // A trailing semantic, `: NAME`.
    if let Some(c) = param.iter().rposition(|&c| c == b':') {
        let rest = &param[c + 1..];
        let w = skip(rest, 0, is_space);
        let e = skip(rest, w, is_word);
        if e > w && skip(rest, e, is_space) == rest.len() {
            param = &param[..c];
        }
    }
    let toks: Vec<&[u8]> = tokens(param, true)
        .into_iter()
        .filter(|t| !MODIFIERS.contains(t))
        .collect();
    let (typ, arr): (&[u8], Vec<u8>) = match toks.len() {
        0 => return Vec::new(),
        1 => (toks[0], Vec::new()),
        _ => (
            toks[0],
            toks[2..]
                .iter()
                .filter(|t| t.starts_with(b"["))
                .flat_map(|t| t.iter().copied())
                .collect(),
        ),
    };
    let mut key = norm_type(typ);
    key.extend(arr);
    key
}

/// A macro body line's parameter type, as written.
fn param_key_raw(param: &[u8]) -> Vec<u8> {
    tokens(before_default(param), false)
        .into_iter()
        .find(|t| !MODIFIERS.contains(t))
        .unwrap_or_default()
        .to_vec()
}

/// `#define NAME(FunctionName …`: NAME.
fn macro_definition(l: &[u8]) -> Option<&[u8]> {
    let i = skip(l, 0, is_space);
    if l.get(i) != Some(&b'#') {
        return None;
    }
    let i = skip(l, i + 1, is_space);
    if !l[i..].starts_with(b"define") {
        return None;
    }
    let i = i + 6;
    let j = skip(l, i, is_space);
    let e = skip(l, j, is_word);
    if j == i || e == j {
        return None;
    }
    let k = skip(l, e, is_space);
    if l.get(k) != Some(&b'(') {
        return None;
    }
    let k = skip(l, k + 1, is_space);
    (l[k..].starts_with(b"FunctionName") && word_ends(l, k + 12)).then_some(&l[j..e])
}

/// `TYPE FunctionName(PARAMS)` at the start of a macro body line: PARAMS.
fn macro_body_line(l: &[u8]) -> Option<&[u8]> {
    let i = skip(l, 0, is_space);
    let e = skip(l, i, is_word);
    let j = skip(l, e, is_space);
    if e == i || j == e || !l[j..].starts_with(b"FunctionName") {
        return None;
    }
    let k = skip(l, j + 12, is_space);
    if l.get(k) != Some(&b'(') {
        return None;
    }
    let close = l[k + 1..].iter().position(|&c| c == b')')?;
    Some(&l[k + 1..k + 1 + close])
}

/// One overload an overload-generating macro emits.
#[derive(Clone, Debug)]
struct MacroLine {
    line: usize,
    types: Vec<Vec<u8>>,
    half: u8,
    raw: Vec<Vec<u8>>,
}

/// Overload-generating macros, in order of first definition; later definitions of the same name
/// (`#ifdef` variants) are merged.
type Macros = Vec<(Vec<u8>, Vec<MacroLine>)>;

fn macro_entry<'a>(macros: &'a mut Macros, name: &[u8]) -> &'a mut Vec<MacroLine> {
    let k = match macros.iter().position(|(n, _)| n == name) {
        Some(k) => k,
        None => {
            macros.push((name.to_vec(), Vec::new()));
            macros.len() - 1
        }
    };
    &mut macros[k].1
}

fn macro_bodies(t: &[u8]) -> Macros {
    let lines: Vec<&[u8]> = t.split(|&c| c == b'\n').collect();
    let mut out = Macros::new();
    let mut i = 0;
    while i < lines.len() {
        let Some(name) = macro_definition(lines[i]) else {
            i += 1;
            continue;
        };
        let entry = macro_entry(&mut out, name);
        let mut j = i + 1;
        while j < lines.len() && rstrip(lines[j - 1]).ends_with(b"\\") {
            if let Some(params) = macro_body_line(lines[j]) {
                let raw: Vec<Vec<u8>> = split_params(params)
                    .into_iter()
                    .map(param_key_raw)
                    .collect();
                entry.push(MacroLine {
                    line: j,
                    types: raw.iter().map(|t| norm_type(t)).collect(),
                    half: raw.iter().map(|t| halfness(t)).max().unwrap_or(0),
                    raw,
                });
            }
            j += 1;
        }
        i = j;
    }
    out
}

/// Step 1: in overload-generating macros, each half line whose parameter types equal those of a float
/// line of the same macro becomes a bare continuation line.
fn patch_macros(t: &[u8], report: &mut Vec<String>, rel: &str) -> Result<Vec<u8>, String> {
    let bodies = macro_bodies(t);
    if bodies.is_empty() {
        return Ok(t.to_vec());
    }
    let mut lines: Vec<Vec<u8>> = t.split(|&c| c == b'\n').map(<[u8]>::to_vec).collect();
    for (name, entries) in &bodies {
        let floats: Vec<&Vec<Vec<u8>>> = entries
            .iter()
            .filter(|e| e.half == 0)
            .map(|e| &e.types)
            .collect();
        for e in entries {
            if e.half > 0 && floats.contains(&&e.types) {
                if !rstrip(&lines[e.line]).ends_with(b"\\") {
                    return Err(format!("{rel}:{}: a macro line without `\\`", e.line + 1));
                }
                report.push(format!(
                    "{rel}:{}  macro {}: removed line `{}`",
                    e.line + 1,
                    text(name),
                    text(strip(&lines[e.line]))
                ));
                lines[e.line] = b"    \\".to_vec();
            }
        }
    }
    Ok(lines.join(&b'\n'))
}

/// glslang accepts only a plain `=` into a matrix swizzle of several elements ("only simple assignment to
/// non-simple matrix swizzle is supported"); HDRP's ShaderVariables.hlsl (ApplyCameraTranslationToMatrix)
/// writes `m._m03_m13_m23 -= v;`. Such a statement, alone on its line, becomes one compound assignment
/// per element on the same line, `{ float3 glslang_patch_v = (v); m._m03 -= glslang_patch_v.x; … }` (the
/// same effect: v evaluated once, each element updated).
fn patch_matrix_swizzle_compound(t: &[u8], report: &mut Vec<String>, rel: &str) -> Vec<u8> {
    let mut lines: Vec<Vec<u8>> = t.split(|&c| c == b'\n').map(<[u8]>::to_vec).collect();
    for (n, line) in lines.iter_mut().enumerate() {
        let body = rstrip(line);
        let indent = line.len() - lstrip(line).len();
        let s = &body[indent.min(body.len())..];
        let name_end = skip(s, 0, is_word);
        if name_end == 0 || !is_ident_start(s[0]) || s.get(name_end) != Some(&b'.') {
            continue;
        }
        // `_mRC` repeated, at least twice.
        let mut k = name_end + 1;
        let mut elements = 0;
        while s.len() >= k + 4
            && s[k] == b'_'
            && s[k + 1] == b'm'
            && s[k + 2].is_ascii_digit()
            && s[k + 3].is_ascii_digit()
        {
            k += 4;
            elements += 1;
        }
        if elements < 2 || (k < s.len() && is_word(s[k])) {
            continue;
        }
        let j = skip(s, k, is_space);
        let Some(&op) = s.get(j) else { continue };
        if !matches!(op, b'+' | b'-' | b'*' | b'/')
            || s.get(j + 1) != Some(&b'=')
            || !s.ends_with(b";")
        {
            continue;
        }
        let name = &s[..name_end];
        let value = strip(&s[j + 2..s.len() - 1]);
        let mut out = line[..indent].to_vec();
        out.extend_from_slice(format!("{{ float{elements} glslang_patch_v = (").as_bytes());
        out.extend_from_slice(value);
        out.extend_from_slice(b");");
        for (e, c) in (0..elements).zip([b'x', b'y', b'z', b'w']) {
            let at = name_end + 1 + 4 * e;
            out.push(b' ');
            out.extend_from_slice(name);
            out.push(b'.');
            out.extend_from_slice(&s[at..at + 4]);
            out.extend_from_slice(&[b' ', op, b'=', b' ']);
            out.extend_from_slice(b"glslang_patch_v.");
            out.push(c);
            out.push(b';');
        }
        out.extend_from_slice(b" }");
        report.push(format!(
            "{rel}:{}  matrix swizzle: `{}` -> `{}`",
            n + 1,
            text(s),
            text(&out[indent..])
        ));
        *line = out;
    }
    lines.join(&b'\n')
}

/// A tree's files as lines, for the patches that work line by line; a file that is not UTF-8 (none of
/// SRP's is) has no lines and is left alone.
fn tree_lines(texts: &[Vec<u8>]) -> Vec<Vec<String>> {
    texts
        .iter()
        .map(|t| {
            std::str::from_utf8(t).map_or_else(
                |_| Vec::new(),
                |t| t.split('\n').map(str::to_owned).collect(),
            )
        })
        .collect()
}

/// [`tree_lines`] back into the texts (the files with lines only).
fn write_back(texts: &mut [Vec<u8>], lines: &[Vec<String>]) {
    for (t, ls) in texts.iter_mut().zip(lines) {
        if !ls.is_empty() {
            *t = ls.join("\n").into_bytes();
        }
    }
}

/// glslang cannot put a buffer in a struct: SRP's `struct S { StructuredBuffer<T> m; … }` filled with
/// `s.m = G;` (HDRP's HDShadowContext.shadowDatas = _HDShadowDatas, SRP core's APVResources.index =
/// _APVResIndex) is "could not create assignment" there, while FXC and DXC inline it. Each such member
/// that is only ever assigned from one global G becomes G itself: the member and its assignments become
/// empty lines, `s.m[` / `a.b.m[` in the files that name S read `G[`, and G's declaration moves to the
/// front of S's line (S precedes every use of its members; G's own line becomes empty). Line numbers
/// stay; every change is reported. A member assigned from more than one global is an error.
fn patch_struct_buffers(
    files: &[PathBuf],
    lines: &mut [Vec<String>],
    rel: &dyn Fn(&Path) -> String,
    report: &mut Vec<String>,
) -> Result<(), String> {
    struct Member {
        file: usize,
        struct_line: usize,
        line: usize,
        ty: String,
        name: String,
        owner: String,
    }
    let ident = |w: &str| {
        !w.is_empty()
            && w.bytes().all(|c| c.is_ascii_alphanumeric() || c == b'_')
            && !w.as_bytes()[0].is_ascii_digit()
    };
    // 1. Buffer members of structs (and how many struct members have each name).
    let mut members = Vec::new();
    let mut member_names: BTreeMap<String, usize> = BTreeMap::new();
    for (f, ls) in lines.iter().enumerate() {
        let mut current: Option<(String, usize)> = None;
        let mut depth = 0i32;
        for (n, l) in ls.iter().enumerate() {
            let t = l.trim();
            if depth == 0 {
                if let Some(rest) = t.strip_prefix("struct ") {
                    let name = rest
                        .split(|c: char| c.is_whitespace() || c == '{')
                        .next()
                        .unwrap_or("");
                    if ident(name) && !t.ends_with(';') {
                        current = Some((name.to_owned(), n));
                    }
                }
            }
            if let Some((owner, struct_line)) = &current {
                if depth == 1 && t.ends_with(';') {
                    let name = t[..t.len() - 1]
                        .rsplit(|c: char| c.is_whitespace())
                        .next()
                        .unwrap_or("");
                    *member_names.entry(name.to_owned()).or_insert(0usize) += 1;
                }
                if depth == 1 && t.starts_with("StructuredBuffer<") && t.ends_with(';') {
                    if let Some(close) = t.find('>') {
                        let ty = t[..=close].to_owned();
                        let name = t[close + 1..t.len() - 1].trim().to_owned();
                        if ident(&name) {
                            members.push(Member {
                                file: f,
                                struct_line: *struct_line,
                                line: n,
                                ty,
                                name,
                                owner: owner.clone(),
                            });
                        }
                    }
                }
            }
            depth += t.matches('{').count() as i32 - t.matches('}').count() as i32;
            if depth <= 0 && current.is_some() && t.contains('}') {
                current = None;
                depth = 0;
            }
        }
    }
    for m in &members {
        // 2. Its assignments `x.m = G;` and the one global G.
        let mut assignments = Vec::new();
        let mut globals = std::collections::BTreeSet::new();
        for (f, ls) in lines.iter().enumerate() {
            for (n, l) in ls.iter().enumerate() {
                let t = l.trim();
                let Some((lhs, rhs)) = t.strip_suffix(';').and_then(|t| t.split_once(" = ")) else {
                    continue;
                };
                let rhs = rhs.trim();
                // `x.m = G;` with G a buffer of the member's type declared beside the struct (another
                // struct's member of the same name is assigned from something else).
                let declared = |l: &String| {
                    let t = l.split_whitespace().collect::<Vec<_>>().join(" ");
                    t == format!("{} {rhs};", m.ty)
                        || t.starts_with(&format!("GLOBAL_RESOURCE({}, {rhs},", m.ty))
                };
                if lhs
                    .strip_suffix(m.name.as_str())
                    .and_then(|x| x.strip_suffix('.'))
                    .is_some_and(ident)
                    && ident(rhs)
                    && lines[m.file]
                        .iter()
                        .enumerate()
                        .any(|(k, l)| k != m.line && declared(l))
                {
                    assignments.push((f, n));
                    globals.insert(rhs.to_owned());
                }
            }
        }
        if globals.is_empty() {
            continue;
        }
        if globals.len() > 1 {
            return Err(format!(
                "{}: {}.{} is assigned from {globals:?}; glslang_patch can only make a buffer member that \
                 has one source the global itself",
                rel(&files[m.file]),
                m.owner,
                m.name
            ));
        }
        let g = globals.into_iter().next().expect("one global");
        // 3. G's declaration, in the struct's file.
        let plain = format!("{} {g};", m.ty);
        let global_resource = format!("GLOBAL_RESOURCE({}, {g},", m.ty);
        let decl = lines[m.file].iter().enumerate().position(|(k, l)| {
            let t = l.split_whitespace().collect::<Vec<_>>().join(" ");
            k != m.line && (t == plain || t.starts_with(&global_resource))
        });
        let Some(decl) = decl else {
            return Err(format!(
                "{}: {}.{} is assigned from {g}, which is not declared in that file",
                rel(&files[m.file]),
                m.owner,
                m.name
            ));
        };
        let file = rel(&files[m.file]);
        report.push(format!(
            "{file}:{}  buffer member {}.{} -> the global {g} (declared on line {} instead of {})",
            m.line + 1,
            m.owner,
            m.name,
            m.struct_line + 1,
            decl + 1
        ));
        lines[m.file][m.line] = String::new();
        lines[m.file][decl] = String::new();
        let s = &mut lines[m.file][m.struct_line];
        let indent = s.len() - s.trim_start().len();
        s.insert_str(indent, &format!("{plain} "));
        for (f, n) in assignments {
            report.push(format!(
                "{}:{}  removed `{}`",
                rel(&files[f]),
                n + 1,
                lines[f][n].trim()
            ));
            lines[f][n] = String::new();
        }
        // 4. Reads `a.b.m[`: everywhere when no other struct has a member of that name, else in the
        // files that name the struct.
        let needle = format!(".{}[", m.name);
        let unique = member_names.get(&m.name).copied().unwrap_or(0) <= 1;
        for (f, ls) in lines.iter_mut().enumerate() {
            if !unique && !ls.iter().any(|l| l.contains(&m.owner)) {
                continue;
            }
            for (n, l) in ls.iter_mut().enumerate() {
                let mut changed = false;
                while let Some(at) = l.find(&needle) {
                    let start = l[..at]
                        .rfind(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '.'))
                        .map_or(0, |i| i + 1);
                    if start == at {
                        break;
                    }
                    l.replace_range(start..at + needle.len() - 1, &g);
                    changed = true;
                }
                if changed {
                    report.push(format!("{}:{}  reads {g}[…]", rel(&files[f]), n + 1));
                }
            }
        }
    }
    Ok(())
}

/// FXC's preprocessor expands a macro's arguments before counting them, so SRP core's EntityLighting.hlsl
/// can alias `#define SAMPLE_TEXTURE2D_LIGHTMAP SAMPLE_TEXTURE2D_ARRAY` and call it with
/// `LIGHTMAP_EXTRA_ARGS_USE` (`uv, slice`) as one argument; glslang counts first ("Too few args"). An
/// object-like macro whose body is one function-like macro's name, used only as a call with the same
/// number of arguments n everywhere, becomes function-like with n parameters, so the arguments are
/// expanded before the aliased macro sees them (the same expansion). Line numbers stay.
fn patch_macro_aliases(
    files: &[PathBuf],
    lines: &mut [Vec<String>],
    rel: &dyn Fn(&Path) -> String,
    report: &mut Vec<String>,
) {
    let is_word = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let define = |l: &str| -> Option<(String, String)> {
        let t = l
            .trim_start()
            .strip_prefix('#')?
            .trim_start()
            .strip_prefix("define")?;
        if !t.starts_with(char::is_whitespace) {
            return None;
        }
        let t = t.trim();
        let name_end = t.find(|c: char| !is_word(c)).unwrap_or(t.len());
        let (name, rest) = t.split_at(name_end);
        if name.is_empty() || rest.starts_with('(') {
            return None;
        }
        Some((name.to_owned(), rest.trim().to_owned()))
    };
    let mut function_like = BTreeMap::new();
    for ls in lines.iter() {
        for l in ls {
            if let Some(t) = l
                .trim_start()
                .strip_prefix('#')
                .map(str::trim_start)
                .and_then(|t| t.strip_prefix("define "))
            {
                let t = t.trim_start();
                let end = t.find(|c: char| !is_word(c)).unwrap_or(t.len());
                if t[end..].starts_with('(') {
                    function_like.insert(t[..end].to_owned(), ());
                }
            }
        }
    }
    // Aliases: (file, line, alias, target).
    let mut aliases = Vec::new();
    for (f, ls) in lines.iter().enumerate() {
        for (n, l) in ls.iter().enumerate() {
            if let Some((name, body)) = define(l) {
                if function_like.contains_key(&body)
                    && !body.is_empty()
                    && body.chars().all(is_word)
                {
                    aliases.push((f, n, name, body));
                }
            }
        }
    }
    // The argument count of every use of `name` (None: a use that is not a call, or two counts), in
    // the files joined once (the rewrites below change only `#define` lines, which it skips).
    let joined: Vec<String> = lines.iter().map(|ls| ls.join("\n")).collect();
    let arity = |name: &str| -> Option<usize> {
        let mut count = None;
        for text in &joined {
            let mut from = 0;
            while let Some(at) = text[from..].find(name).map(|i| i + from) {
                from = at + name.len();
                let before = text[..at].chars().next_back();
                let after = text[from..].chars().next();
                if before.is_some_and(is_word) || after.is_some_and(is_word) {
                    continue;
                }
                let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
                let head = text[line_start..at].trim_start();
                if head.starts_with('#') {
                    continue; // #define / #undef / #ifdef of it
                }
                let rest = text[from..].trim_start();
                if !rest.starts_with('(') {
                    return None;
                }
                let (mut depth, mut commas) = (0, 0);
                for c in rest.chars() {
                    match c {
                        '(' => depth += 1,
                        ')' => {
                            depth -= 1;
                            if depth == 0 {
                                break;
                            }
                        }
                        ',' if depth == 1 => commas += 1,
                        _ => {}
                    }
                }
                match count {
                    None => count = Some(commas + 1),
                    Some(c) if c == commas + 1 => {}
                    Some(_) => return None,
                }
            }
        }
        count
    };
    for (f, n, name, body) in aliases {
        let Some(k) = arity(&name) else {
            continue;
        };
        let params: Vec<String> = (0..k).map(|i| format!("glslang_patch_a{i}")).collect();
        let ls = &mut lines[f];
        let indent: String = ls[n].chars().take_while(|c| c.is_whitespace()).collect();
        let new = format!(
            "{indent}#define {name}({p}) {body}({p})",
            p = params.join(", ")
        );
        report.push(format!(
            "{}:{}  macro alias: `{}` -> `{}`",
            rel(&files[f]),
            n + 1,
            ls[n].trim(),
            new.trim()
        ));
        ls[n] = new;
    }
}

/// An overload's name and parameter types as glslang sees them.
type Key = (Vec<u8>, Vec<Vec<u8>>);

/// A byte range.
type Span = (usize, usize);

/// One overload: a function definition, or one that a macro invocation emits.
#[derive(Clone, Debug)]
struct Overload {
    key: Key,
    half: u8,
    start: usize,
    end: usize,
    /// The `#if` stack at its first line: (group, branch) pairs.
    cond: Vec<(usize, usize)>,
    desc: Vec<u8>,
    /// The macro that emits it (None: a function definition).
    via: Option<Vec<u8>>,
}

/// A `FUNC_HEAD` match: `RET NAME(PARAMS) [: SEMANTIC] {` (spans of RET, NAME, PARAMS; the end).
struct Head {
    ret: Span,
    name: Span,
    params: Span,
    end: usize,
}

/// The rest of a function head after its return type `seg[s..k]`.
fn head_rest(seg: &[u8], s: usize, k: usize) -> Option<Head> {
    let n = seg.len();
    if !seg.get(k).is_some_and(|&c| is_space(c)) {
        return None;
    }
    let p = skip(seg, k, is_space);
    if !seg.get(p).is_some_and(|&c| is_ident_start(c)) {
        return None;
    }
    let name = (p, skip(seg, p, is_word));
    let mut p = skip(seg, name.1, is_space);
    if seg.get(p) != Some(&b'(') {
        return None;
    }
    let plain = |c: u8| !matches!(c, b';' | b'{' | b'}' | b'(' | b')');
    let first = p + 1;
    p = skip(seg, first, plain);
    loop {
        match seg.get(p) {
            Some(b')') => break,
            Some(b'(') => {
                p = skip(seg, p + 1, |c| c != b'(' && c != b')');
                if seg.get(p) != Some(&b')') {
                    return None;
                }
                p = skip(seg, p + 1, plain);
            }
            _ => return None,
        }
    }
    let params = (first, p);
    let mut p = skip(seg, p + 1, is_space);
    if seg.get(p) == Some(&b':') {
        let w = skip(seg, p + 1, is_space);
        let e = skip(seg, w, is_word);
        if e == w {
            return None;
        }
        p = skip(seg, e, is_space);
    }
    (p < n && seg[p] == b'{').then_some(Head {
        ret: (s, k),
        name,
        params,
        end: p + 1,
    })
}

/// A function head starting at `s` (the return type is the shortest that works).
fn head_at(seg: &[u8], s: usize) -> Option<Head> {
    if !is_ident_start(*seg.get(s)?) {
        return None;
    }
    let in_ret = |c: u8| is_word(c) || matches!(c, b'<' | b'>' | b',' | b' ');
    let mut k = s + 1;
    loop {
        if let Some(h) = head_rest(seg, s, k) {
            return Some(h);
        }
        if k < seg.len() && in_ret(seg[k]) {
            k += 1;
        } else {
            return None;
        }
    }
}

/// The last of the non-overlapping function heads in `seg`, leftmost first.
fn last_head(seg: &[u8]) -> Option<Head> {
    let mut last = None;
    let mut pos = 0;
    while let Some(h) = (pos..seg.len()).find_map(|s| head_at(seg, s)) {
        pos = h.end;
        last = Some(h);
    }
    last
}

/// `MACRO(NAME,` or `MACRO(NAME)` at a line start `q`: (macro span, name span, end).
fn invocation_at(c: &[u8], q: usize) -> Option<(Span, Span, usize)> {
    let upper = |b: u8| b.is_ascii_uppercase() || b == b'_';
    let p = skip(c, q, |b| b == b' ' || b == b'\t');
    if !c.get(p).is_some_and(|&b| upper(b)) {
        return None;
    }
    let macro_name = (p, skip(c, p + 1, |b| upper(b) || b.is_ascii_digit()));
    let p = skip(c, macro_name.1, is_space);
    if c.get(p) != Some(&b'(') {
        return None;
    }
    let w = skip(c, p + 1, is_space);
    let e = skip(c, w, is_word);
    if e == w {
        return None;
    }
    let p = skip(c, e, is_space);
    matches!(c.get(p), Some(b',' | b')')).then_some((macro_name, (w, e), p + 1))
}

fn boundary_after(d: &[u8], word: &[u8]) -> bool {
    d.starts_with(word) && word_ends(d, word.len())
}

/// Every overload in a file: top-level function definitions and invocations of `macros`.
fn analyse(t: &[u8], macros: &Macros) -> Vec<Overload> {
    let clean = strip_comments(t);
    let lines: Vec<&[u8]> = clean.split(|&c| c == b'\n').collect();
    let mut cond_at: Vec<Vec<(usize, usize)>> = Vec::with_capacity(lines.len());
    let mut stack: Vec<(usize, usize)> = Vec::new();
    let mut group = 0;
    let mut pp_line = vec![false; lines.len()];
    let mut in_define = false;
    for (ln, l) in lines.iter().enumerate() {
        let s = strip(l);
        if in_define {
            pp_line[ln] = true;
            in_define = s.ends_with(b"\\");
            cond_at.push(stack.clone());
            continue;
        }
        if s.first() == Some(&b'#') {
            pp_line[ln] = true;
            let d = strip(&s[1..]);
            let after_if = d.strip_prefix(b"if".as_slice());
            if after_if.is_some_and(|r| {
                boundary_after(r, b"ndef") || boundary_after(r, b"def") || word_ends(r, 0)
            }) {
                group += 1;
                stack.push((group, 0));
            } else if (boundary_after(d, b"elif") || boundary_after(d, b"else"))
                && !stack.is_empty()
            {
                if let Some(top) = stack.last_mut() {
                    top.1 += 1;
                }
            } else if boundary_after(d, b"endif") && !stack.is_empty() {
                stack.pop();
            } else if boundary_after(d, b"define") {
                in_define = s.ends_with(b"\\");
            }
        }
        cond_at.push(stack.clone());
    }
    let mut offs = Vec::with_capacity(lines.len());
    let mut o = 0;
    for l in &lines {
        offs.push(o);
        o += l.len() + 1;
    }
    let line_of = |pos: usize| offs.partition_point(|&o| o <= pos).saturating_sub(1);
    // Brace scanning without the preprocessor lines.
    let mut scan = clean.clone();
    for (ln, l) in lines.iter().enumerate() {
        if pp_line[ln] {
            scan[offs[ln]..offs[ln] + l.len()].fill(b' ');
        }
    }
    let mut recs = Vec::new();
    let n = scan.len();
    let (mut depth, mut i, mut seg_start) = (0i64, 0, 0);
    while i < n {
        match scan[i] {
            b'{' => {
                if depth == 0 {
                    let seg = &scan[seg_start..=i];
                    if let Some(h) = last_head(seg).filter(|h| h.end == seg.len()) {
                        let ret_words = split_ws(&seg[h.ret.0..h.ret.1]);
                        let ret = ret_words.last().copied().unwrap_or_default();
                        let name = &seg[h.name.0..h.name.1];
                        let upper = ret.iter().any(u8::is_ascii_uppercase)
                            && !ret.iter().any(u8::is_ascii_lowercase);
                        if !KEYWORDS.contains(&name) && !KEYWORDS.contains(&ret) && !upper {
                            let mut d = 0;
                            let mut j = i;
                            while j < n {
                                if scan[j] == b'{' {
                                    d += 1;
                                } else if scan[j] == b'}' {
                                    d -= 1;
                                    if d == 0 {
                                        break;
                                    }
                                }
                                j += 1;
                            }
                            let (sl, el) = (line_of(seg_start + h.ret.0), line_of(j));
                            let params = &seg[h.params.0..h.params.1];
                            let key = (
                                name.to_vec(),
                                split_params(params).into_iter().map(param_key).collect(),
                            );
                            let mut sig = strip(&seg[h.ret.0..h.ret.1]).to_vec();
                            sig.push(b' ');
                            sig.extend_from_slice(name);
                            sig.push(b'(');
                            sig.extend(split_ws(params).join(&b' '));
                            sig.push(b')');
                            recs.push(Overload {
                                key,
                                half: halfness(&sig),
                                start: sl,
                                end: el,
                                cond: cond_at[sl].clone(),
                                desc: sig,
                                via: None,
                            });
                            i = j + 1;
                            seg_start = i;
                            continue;
                        }
                    }
                }
                depth += 1;
            }
            b'}' => {
                depth -= 1;
                if depth == 0 {
                    seg_start = i + 1;
                }
            }
            b';' if depth == 0 => seg_start = i + 1,
            _ => {}
        }
        i += 1;
    }
    // Invocations of the overload-generating macros.
    let mut after = 0;
    let line_starts = std::iter::once(0).chain(
        clean
            .iter()
            .enumerate()
            .filter(|(_, &c)| c == b'\n')
            .map(|(k, _)| k + 1),
    );
    for q in line_starts {
        if q < after {
            continue;
        }
        let Some((m, nm, end)) = invocation_at(&clean, q) else {
            continue;
        };
        after = end;
        let macro_name = &clean[m.0..m.1];
        let Some((_, entries)) = macros.iter().find(|(k, _)| k == macro_name) else {
            continue;
        };
        let ln = line_of(m.0);
        if pp_line[ln] {
            continue;
        }
        let name = &clean[nm.0..nm.1];
        for e in entries {
            let raw: Vec<String> = e.raw.iter().map(|r| text(r)).collect();
            recs.push(Overload {
                key: (name.to_vec(), e.types.clone()),
                half: e.half,
                start: ln,
                end: ln,
                cond: cond_at[ln].clone(),
                desc: format!(
                    "{}({}) [via {}]",
                    text(name),
                    raw.join(", "),
                    text(macro_name)
                )
                .into_bytes(),
                via: Some(macro_name.to_vec()),
            });
        }
    }
    recs
}

/// Both are active together whenever the outer one is: one `#if` stack is a prefix of the other.
fn coexist(a: &[(usize, usize)], b: &[(usize, usize)]) -> bool {
    let n = a.len().min(b.len());
    a[..n] == b[..n]
}

/// Step 2 for one file: (removed, the overload it duplicates), in file order.
fn collisions(recs: &[Overload]) -> Vec<(&Overload, &Overload)> {
    let mut order: Vec<&Key> = Vec::new();
    let mut by_key: HashMap<&Key, Vec<&Overload>> = HashMap::new();
    for r in recs {
        let group = by_key.entry(&r.key).or_default();
        if group.is_empty() {
            order.push(&r.key);
        }
        group.push(r);
    }
    let mut removals = Vec::new();
    for key in order {
        let mut rs = by_key[key].clone();
        if rs.len() < 2 {
            continue;
        }
        rs.sort_by_key(|r| (r.half, r.start));
        let mut kept: Vec<&Overload> = Vec::new();
        for r in rs {
            match kept.iter().find(|k| coexist(&k.cond, &r.cond)) {
                Some(k) if r.half > 0 => removals.push((r, *k)),
                _ => kept.push(r),
            }
        }
    }
    removals.sort_by_key(|(r, _)| r.start);
    removals
}

fn remove_overloads(
    t: &[u8],
    removals: &[(&Overload, &Overload)],
    report: &mut Vec<String>,
    rel: &str,
) -> Result<Vec<u8>, String> {
    let mut lines: Vec<Vec<u8>> = t.split(|&c| c == b'\n').map(<[u8]>::to_vec).collect();
    let mut done = std::collections::HashSet::new();
    for (r, k) in removals {
        if r.via.is_some() {
            if k.via == r.via && k.start == r.start {
                continue;
            }
            if !done.insert(r.start) {
                continue;
            }
            let line = text(strip(&lines[r.start]));
            report.push(format!(
                "{rel}:{}  removed macro invocation `{line}` (its min16float overloads duplicate {} at \
                 line {})",
                r.start + 1,
                text(&k.desc),
                k.start + 1
            ));
            lines[r.start] = format!("// [glslang-patch] removed: {line}").into_bytes();
            continue;
        }
        if !done.insert(r.start) {
            continue;
        }
        report.push(format!(
            "{rel}:{}-{}  removed `{}` (duplicates `{}` at line {} under glslang half==float)",
            r.start + 1,
            r.end + 1,
            text(&r.desc),
            text(&k.desc),
            k.start + 1
        ));
        let first = &lines[r.start];
        let lead = first[..first.len() - lstrip(first).len()].to_vec();
        let mut balance = 0;
        for l in &lines[r.start..=r.end] {
            let s = strip(l);
            if let Some(d) = s.strip_prefix(b"#".as_slice()) {
                let d = lstrip(d);
                if d.starts_with(b"if") {
                    balance += 1;
                } else if d.starts_with(b"endif") {
                    balance -= 1;
                }
            }
        }
        if balance != 0 {
            return Err(format!(
                "{rel}:{}: the duplicate overload to remove has unbalanced #if/#endif lines",
                r.start + 1
            ));
        }
        for l in &mut lines[r.start..=r.end] {
            l.clear();
        }
        let mut first = lead;
        first.extend_from_slice(b"// [glslang-patch] removed duplicate half overload: ");
        first.extend_from_slice(&r.desc);
        lines[r.start] = first;
    }
    Ok(lines.join(&b'\n'))
}

/// Copies `src` (of its top-level entries those `keep` accepts) to `dst` (replaced), following links.
fn copy_tree(src: &Path, dst: &Path, keep: &dyn Fn(&str) -> bool) -> Result<(), String> {
    fn copy(src: &Path, dst: &Path) -> Result<(), String> {
        let meta = std::fs::metadata(src).map_err(|e| format!("{}: {e}", src.display()))?;
        if meta.is_dir() {
            std::fs::create_dir_all(dst).map_err(|e| format!("{}: {e}", dst.display()))?;
            for entry in std::fs::read_dir(src).map_err(|e| format!("{}: {e}", src.display()))? {
                let entry = entry.map_err(|e| format!("{}: {e}", src.display()))?;
                copy(&entry.path(), &dst.join(entry.file_name()))?;
            }
            Ok(())
        } else {
            std::fs::copy(src, dst)
                .map(|_| ())
                .map_err(|e| format!("cannot copy {} to {}: {e}", src.display(), dst.display()))
        }
    }
    if dst.exists() {
        std::fs::remove_dir_all(dst).map_err(|e| format!("cannot clear {}: {e}", dst.display()))?;
    }
    std::fs::create_dir_all(dst).map_err(|e| format!("{}: {e}", dst.display()))?;
    for entry in std::fs::read_dir(src).map_err(|e| format!("{}: {e}", src.display()))? {
        let entry = entry.map_err(|e| format!("{}: {e}", src.display()))?;
        if keep(&entry.file_name().to_string_lossy()) {
            copy(&entry.path(), &dst.join(entry.file_name()))?;
        }
    }
    Ok(())
}

fn shader_files(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), String> {
    for entry in std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))? {
        let path = entry.map_err(|e| format!("{}: {e}", dir.display()))?.path();
        if path.is_dir() {
            shader_files(&path, out)?;
        } else {
            let name = path.file_name().unwrap_or_default().to_string_lossy();
            if name.ends_with(".hlsl") || name.ends_with(".cginc") {
                out.push(path);
            }
        }
    }
    Ok(())
}

/// Writes the patched copy of `src` to `dst` (replacing it; of `src`'s top-level entries only those
/// `keep` accepts), with the list of changes in `dst/`[`CHANGES_FILE`]; returns that list.
pub fn patch_tree(
    src: &Path,
    dst: &Path,
    keep: &dyn Fn(&str) -> bool,
) -> Result<Vec<String>, String> {
    use std::os::unix::ffi::OsStrExt;
    copy_tree(src, dst, keep)?;
    let mut files = Vec::new();
    shader_files(dst, &mut files)?;
    files.sort_by(|a, b| a.as_os_str().as_bytes().cmp(b.as_os_str().as_bytes()));
    let rel = |f: &Path| f.strip_prefix(dst).unwrap_or(f).display().to_string();
    let mut texts = Vec::with_capacity(files.len());
    for f in &files {
        texts.push(std::fs::read(f).map_err(|e| format!("{}: {e}", f.display()))?);
    }
    let originals = texts.clone();
    let mut report = Vec::new();
    for (f, t) in files.iter().zip(texts.iter_mut()) {
        *t = patch_macros(t, &mut report, &rel(f))?;
        *t = patch_matrix_swizzle_compound(t, &mut report, &rel(f));
    }
    let mut lines = tree_lines(&texts);
    patch_struct_buffers(&files, &mut lines, &rel, &mut report)?;
    patch_macro_aliases(&files, &mut lines, &rel, &mut report);
    write_back(&mut texts, &lines);
    let mut macros = Macros::new();
    for (f, t) in files.iter().zip(&texts) {
        if f.file_name().is_some_and(|n| n == "Macros.hlsl") {
            for (name, entries) in macro_bodies(t) {
                macro_entry(&mut macros, &name).extend(entries);
            }
        }
    }
    for (f, t) in files.iter().zip(texts.iter_mut()) {
        let recs = analyse(t, &macros);
        let removals = collisions(&recs);
        if !removals.is_empty() {
            *t = remove_overloads(t, &removals, &mut report, &rel(f))?;
        }
    }
    for ((f, t), original) in files.iter().zip(&texts).zip(&originals) {
        if t != original {
            std::fs::write(f, t).map_err(|e| format!("{}: {e}", f.display()))?;
        }
    }
    let log = dst.join(CHANGES_FILE);
    std::fs::write(
        &log,
        format!(
            "xtask glslang_patch: {} -> {}\n{} changes\n{}\n",
            src.display(),
            dst.display(),
            report.len(),
            report.join("\n")
        ),
    )
    .map_err(|e| format!("{}: {e}", log.display()))?;
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_buffer_member_assigned_from_one_global_becomes_that_global() {
        let dir = tempfile::tempdir().unwrap();
        let files = vec![dir.path().join("Ctx.hlsl"), dir.path().join("Use.hlsl")];
        let ctx = "struct Ctx\n{\n    StructuredBuffer<Data>  datas;\n    int other;\n};\n#include \"Use.hlsl\"\nGLOBAL_RESOURCE(StructuredBuffer<Data>, _Datas, REG);\nCtx Init()\n{\n    Ctx c;\n    c.datas = _Datas;\n    return c;\n}\n";
        let usage =
            "float f(Ctx ctx, LoopCtx l) { return ctx.datas[0].x + l.shadow.datas[1].y; }\n";
        let mut texts = vec![ctx.as_bytes().to_vec(), usage.as_bytes().to_vec()];
        let mut report = Vec::new();
        let rel = |p: &Path| p.file_name().unwrap().to_string_lossy().into_owned();
        let mut ls = tree_lines(&texts);
        patch_struct_buffers(&files, &mut ls, &rel, &mut report).unwrap();
        write_back(&mut texts, &ls);
        let c = lines(&texts[0]);
        assert_eq!(c.len(), lines(ctx.as_bytes()).len());
        assert_eq!(c[0], "StructuredBuffer<Data> _Datas; struct Ctx");
        assert_eq!(c[2], "");
        assert_eq!(c[6], "");
        assert_eq!(c[10], "");
        assert_eq!(
            text(&texts[1]),
            "float f(Ctx ctx, LoopCtx l) { return _Datas[0].x + _Datas[1].y; }\n"
        );
        // Two sources: refused.
        let two = format!(
            "{ctx}StructuredBuffer<Data> _Other;\nvoid g(inout Ctx c)\n{{\n    c.datas = _Other;\n    o.datas = notABuffer;\n}}\n"
        );
        let texts = vec![two.into_bytes(), usage.as_bytes().to_vec()];
        let e = patch_struct_buffers(&files, &mut tree_lines(&texts), &rel, &mut Vec::new())
            .unwrap_err();
        assert!(e.contains("Ctx.datas") && e.contains("_Other"), "{e}");
    }

    #[test]
    fn an_alias_of_a_function_like_macro_called_with_a_list_macro_takes_parameters() {
        let files = vec![PathBuf::from("E.hlsl")];
        let src = "#define SAMPLE(t, s, uv, sl) t\n#define ARGS_USE uv, slice\n#define SAMPLE_LM SAMPLE\nfloat f() { return SAMPLE_LM(a, b, ARGS_USE); }\n#define OTHER SAMPLE\nint x = OTHER;\n";
        let mut texts = vec![src.as_bytes().to_vec()];
        let mut report = Vec::new();
        let rel = |p: &Path| p.display().to_string();
        let mut ls = tree_lines(&texts);
        patch_macro_aliases(&files, &mut ls, &rel, &mut report);
        write_back(&mut texts, &ls);
        let l = lines(&texts[0]);
        assert_eq!(l[2], "#define SAMPLE_LM(glslang_patch_a0, glslang_patch_a1, glslang_patch_a2) SAMPLE(glslang_patch_a0, glslang_patch_a1, glslang_patch_a2)");
        // Used without a call: left as it is.
        assert_eq!(l[4], "#define OTHER SAMPLE");
        assert_eq!(report.len(), 1);
    }

    #[test]
    fn matrix_swizzle_compound_assignment_becomes_a_plain_one_on_the_same_line() {
        let src = b"float4x4 f(float4x4 m)\n{\n    m._m03_m13_m23 -= _WorldSpaceCameraPos.xyz;\n    m._m03 += 1.0;\n    x.y -= 2;\n    return m;\n}\n";
        let mut report = Vec::new();
        let out = patch_matrix_swizzle_compound(src, &mut report, "a.hlsl");
        let l = lines(&out);
        assert_eq!(l.len(), lines(src).len());
        assert_eq!(
            l[2],
            "    { float3 glslang_patch_v = (_WorldSpaceCameraPos.xyz); m._m03 -= glslang_patch_v.x; \
             m._m13 -= glslang_patch_v.y; m._m23 -= glslang_patch_v.z; }"
        );
        // One element, or not a matrix swizzle: unchanged.
        assert_eq!(l[3], "    m._m03 += 1.0;");
        assert_eq!(l[4], "    x.y -= 2;");
        assert_eq!(report.len(), 1);
    }

    fn lines(t: &[u8]) -> Vec<String> {
        text(t).split('\n').map(str::to_owned).collect()
    }

    #[test]
    fn half_types_read_as_float() {
        assert_eq!(norm_type(b"half3x3"), b"float3x3");
        assert_eq!(norm_type(b"min16float2"), b"float2");
        assert_eq!(norm_type(b"real4"), b"float4");
        assert_eq!(norm_type(b"Texture2D<half4>"), b"Texture2D<float4>");
        // Not type names: longer words, suffixes out of range.
        assert_eq!(norm_type(b"halfway"), b"halfway");
        assert_eq!(norm_type(b"half5"), b"half5");
        assert_eq!(norm_type(b"unreal"), b"unreal");
        assert_eq!(halfness(b"half f(real x)"), 2);
        assert_eq!(halfness(b"real f(float x)"), 1);
        assert_eq!(halfness(b"float f(float x)"), 0);
    }

    #[test]
    fn parameters_are_keyed_by_type_and_array_only() {
        assert_eq!(param_key(b" in half3 n : NORMAL"), b"float3");
        assert_eq!(param_key(b"const real a = 1.0"), b"float");
        assert_eq!(param_key(b"float4 coeffs[7]"), b"float4[7]");
        assert_eq!(param_key(b"inout Texture2D<half4> t"), b"Texture2D<float4>");
        assert_eq!(param_key(b"  "), b"");
        assert_eq!(
            split_params(b" float a, Foo<int, 2> b, float c[2] "),
            [&b"float a"[..], b" Foo<int, 2> b", b" float c[2]"]
        );
        assert!(split_params(b" void ").is_empty());
    }

    #[test]
    fn comments_become_spaces_and_strings_stay() {
        let t = b"a // x \"q\"\nb /* c\nd */ e \"// s\" f";
        let c = strip_comments(t);
        assert_eq!(c.len(), t.len());
        assert_eq!(text(&c), "a         \nb     \n     e \"// s\" f");
    }

    #[test]
    fn half_lines_of_an_overload_macro_are_blanked() {
        let t = b"#define OVERLOADS(FunctionName, Parameter1, FunctionBody) \\\n\
                  float  FunctionName(float  Parameter1) { FunctionBody; } \\\n\
                  half   FunctionName(half   Parameter1) { FunctionBody; } \\\n\
                  float2 FunctionName(float2 Parameter1) { FunctionBody; } \\\n\
                  min16float3 FunctionName(min16float3 Parameter1) { FunctionBody; } \\\n\
                  int    FunctionName(int    Parameter1) { FunctionBody; }\n\
                  #define HALF_ONLY(FunctionName, Parameter1, FunctionBody) \\\n\
                  half   FunctionName(half   Parameter1) { FunctionBody; }\n";
        let mut report = Vec::new();
        let out = patch_macros(t, &mut report, "M.hlsl").unwrap();
        let (a, b) = (lines(t), lines(&out));
        assert_eq!(a.len(), b.len());
        assert_eq!(b[2], "    \\");
        // min16float3 has no float3 line to collide with; the half-only macro has no float line.
        assert_eq!([&a[..2], &a[3..]].concat(), [&b[..2], &b[3..]].concat());
        assert_eq!(
            report,
            ["M.hlsl:3  macro OVERLOADS: removed line `half   FunctionName(half   Parameter1) { FunctionBody; } \\`"]
        );
    }

    const OVERLOADS: &str = "\
float Twice(float x) { return x * 2; }
/* half Twice(half x) { return x; } */
half Twice(half x)
{
    return x * 2;
}
#if defined(HAS_HALF)
real3 Norm(in real3 v : NORMAL) { return v; }
#if PRECISE
half3 Norm(half3 v) { return v; }
#endif
#endif
float3 Norm(float3 v) { return v; }
#if A
float Pick(float a) { return a; }
#else
half Pick(half a) { return a; }
#endif
struct S { float Twice(float y); };
";

    #[test]
    fn the_half_member_of_each_colliding_pair_goes_and_line_numbers_stay() {
        let recs = analyse(OVERLOADS.as_bytes(), &Macros::new());
        let names: Vec<String> = recs.iter().map(|r| text(&r.desc)).collect();
        assert_eq!(
            names,
            [
                "float Twice(float x)",
                "half Twice(half x)",
                "real3 Norm(in real3 v : NORMAL)",
                "half3 Norm(half3 v)",
                "float3 Norm(float3 v)",
                "float Pick(float a)",
                "half Pick(half a)",
            ]
        );
        let removals = collisions(&recs);
        let mut report = Vec::new();
        let out = remove_overloads(OVERLOADS.as_bytes(), &removals, &mut report, "F.hlsl").unwrap();
        let (a, b) = (lines(OVERLOADS.as_bytes()), lines(&out));
        assert_eq!(a.len(), b.len());
        assert_eq!(
            b[2],
            "// [glslang-patch] removed duplicate half overload: half Twice(half x)"
        );
        assert_eq!(b[3..6], ["", "", ""]);
        // Both nested Norm overloads are active wherever float3 Norm is (top level): both go.
        assert!(b[7].starts_with("// [glslang-patch] removed duplicate half overload: real3 Norm"));
        assert!(b[9].starts_with("// [glslang-patch] removed duplicate half overload: half3 Norm"));
        // Sibling branches: kept.
        assert_eq!(b[16], a[16]);
        for k in [0, 1, 6, 8, 10, 11, 12, 13, 14, 15, 17, 18] {
            assert_eq!(a[k], b[k], "line {}", k + 1);
        }
        assert_eq!(
            report,
            [
                "F.hlsl:3-6  removed `half Twice(half x)` (duplicates `float Twice(float x)` at line 1 \
                 under glslang half==float)",
                "F.hlsl:8-8  removed `real3 Norm(in real3 v : NORMAL)` (duplicates `float3 Norm(float3 v)` \
                 at line 13 under glslang half==float)",
                "F.hlsl:10-10  removed `half3 Norm(half3 v)` (duplicates `float3 Norm(float3 v)` at line \
                 13 under glslang half==float)",
            ]
        );
    }

    #[test]
    fn a_macro_invocation_that_repeats_float_overloads_is_commented_out() {
        let macros_hlsl = b"#define ONE_FLT(FunctionName, Parameter1, FunctionBody) \\\n\
            float FunctionName(float Parameter1) { FunctionBody; }\n\
            #define ONE_HALF(FunctionName, Parameter1, FunctionBody) \\\n\
            min16float FunctionName(min16float Parameter1) { FunctionBody; }\n";
        let user = b"ONE_FLT(Sq, x, return x * x)\n  ONE_HALF(Sq, x, return x * x)\nONE_HALF(Cube, x, return x)\n";
        let macros = macro_bodies(macros_hlsl);
        let recs = analyse(user, &macros);
        assert_eq!(recs.len(), 3);
        let mut report = Vec::new();
        let out = remove_overloads(user, &collisions(&recs), &mut report, "U.hlsl").unwrap();
        assert_eq!(
            text(&out),
            "ONE_FLT(Sq, x, return x * x)\n// [glslang-patch] removed: ONE_HALF(Sq, x, return x * x)\n\
             ONE_HALF(Cube, x, return x)\n"
        );
        assert_eq!(
            report,
            ["U.hlsl:2  removed macro invocation `ONE_HALF(Sq, x, return x * x)` (its min16float \
              overloads duplicate Sq(float) [via ONE_FLT] at line 1)"]
        );
    }

    #[test]
    fn a_removal_across_unbalanced_preprocessor_lines_is_refused() {
        let t =
            b"float F(float x) { return x; }\nhalf F(half x)\n{\n#if A\n    return x;\n}\n#endif\n";
        let recs = analyse(t, &Macros::new());
        let mut report = Vec::new();
        assert!(remove_overloads(t, &collisions(&recs), &mut report, "X.hlsl").is_err());
    }

    #[test]
    fn a_tree_is_copied_patched_and_logged() {
        let src = tempfile::tempdir().unwrap();
        let dst = tempfile::tempdir().unwrap();
        let lib = src.path().join("Packages/lib/ShaderLibrary");
        std::fs::create_dir_all(&lib).unwrap();
        std::fs::create_dir_all(src.path().join("Other")).unwrap();
        std::fs::write(src.path().join("Other/skip.hlsl"), "x").unwrap();
        std::fs::write(
            lib.join("Macros.hlsl"),
            "#define PAIR(FunctionName, Parameter1, FunctionBody) \\\n\
             half FunctionName(half Parameter1) { FunctionBody; } \\\n\
             float FunctionName(float Parameter1) { FunctionBody; }\n",
        )
        .unwrap();
        let common = "float G(float a) { return a; }\r\nhalf G(half a) { return a; }\r\n";
        std::fs::write(lib.join("Common.hlsl"), common).unwrap();
        std::fs::write(lib.join("package.json"), "{}\n").unwrap();
        let out = dst.path().join("copy");
        let report = patch_tree(src.path(), &out, &|n| n == "Packages").unwrap();
        // The macro lines first (step 1), then the overloads.
        assert_eq!(report.len(), 2, "{report:?}");
        assert!(report[0].starts_with("Packages/lib/ShaderLibrary/Macros.hlsl:2  macro PAIR"));
        assert!(
            report[1].starts_with("Packages/lib/ShaderLibrary/Common.hlsl:2-2  removed `half G")
        );
        let lib2 = out.join("Packages/lib/ShaderLibrary");
        assert_eq!(
            std::fs::read_to_string(lib2.join("package.json")).unwrap(),
            "{}\n"
        );
        assert_eq!(
            std::fs::read_to_string(lib2.join("Common.hlsl")).unwrap(),
            "float G(float a) { return a; }\r\n// [glslang-patch] removed duplicate half overload: half \
             G(half a)\n"
        );
        assert!(!out.join("Other").exists());
        let log = std::fs::read_to_string(out.join(CHANGES_FILE)).unwrap();
        assert!(log.contains("\n2 changes\n"), "{log}");
    }
}
