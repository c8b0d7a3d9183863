//! The C# bindings against the C header (native/include/abtf.h):
//!
//! - [`check`]: every function the header exports has a `[DllImport]` in
//!   `unity-package/Runtime/Interop/AbtfNative.cs` (by `EntryPoint`, or the method's own name), no import
//!   names a function the header lacks, and every struct the header defines has a C# mirror of that name
//!   somewhere in `Runtime/Interop`. A function added to the header fails here until C# binds it.
//! - [`c_layout`]: the C layout of every struct the header defines — size, and offset and size of every
//!   scalar element (an array field counts once per element) — as the C compiler lays it out, written to
//!   `c_layout.txt` for the mono test, which compares each mirror's `Marshal.SizeOf` / `Marshal.OffsetOf`
//!   with it.

use super::{output, PACKAGE_DIR};
use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

/// The C header, relative to the workspace root.
pub const HEADER: &str = "native/include/abtf.h";
/// The C# file holding the `[DllImport]`s, relative to the package.
pub const NATIVE_CS: &str = "Runtime/Interop/AbtfNative.cs";
/// The folder holding the struct mirrors, relative to the package.
pub const INTEROP_DIR: &str = "Runtime/Interop";

/// `text` without `/* */` and `//` comments (string literals are not special: the header and the
/// bindings have no comment markers inside strings that matter here).
fn strip_comments(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    loop {
        let at = match (rest.find("//"), rest.find("/*")) {
            (None, None) => {
                out.push_str(rest);
                return out;
            }
            (Some(l), Some(b)) => l.min(b),
            (Some(at), None) | (None, Some(at)) => at,
        };
        out.push_str(&rest[..at]);
        if rest[at..].starts_with("//") {
            // Keep the newline: it ends the comment, not the code.
            rest = rest[at..].find('\n').map_or("", |n| &rest[at + n..]);
        } else {
            out.push(' ');
            rest = rest[at + 2..]
                .find("*/")
                .map_or("", |e| &rest[at + 2 + e + 2..]);
        }
    }
}

fn is_ident(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// The identifier that ends right before byte `end` of `s` (skipping whitespace), if any.
fn ident_before(s: &str, end: usize) -> Option<&str> {
    let b = s.as_bytes();
    let mut e = end;
    while e > 0 && b[e - 1].is_ascii_whitespace() {
        e -= 1;
    }
    let mut start = e;
    while start > 0 && is_ident(b[start - 1]) {
        start -= 1;
    }
    (start < e).then(|| &s[start..e])
}

/// Every function the header declares: an `abtf_…` identifier followed by `(` outside comments, at
/// the top level (not inside a struct body or an argument list).
pub fn header_functions(header: &str) -> BTreeSet<String> {
    let code = strip_comments(header);
    let mut out = BTreeSet::new();
    let (mut braces, mut parens) = (0i32, 0i32);
    for (i, c) in code.char_indices() {
        match c {
            '{' => braces += 1,
            '}' => braces -= 1,
            ')' => parens -= 1,
            '(' => {
                // `extern "C" {` opens a brace that holds the declarations: only struct bodies nest
                // deeper than it, and they hold no function declarations.
                if parens == 0 && braces <= 1 {
                    if let Some(name) = ident_before(&code, i) {
                        if name.starts_with("abtf_") {
                            out.insert(name.to_owned());
                        }
                    }
                }
                parens += 1;
            }
            _ => {}
        }
    }
    out
}

/// A struct's fields in order: (name, element count).
pub type Fields = Vec<(String, u32)>;

/// Every struct the header defines with a body (`typedef struct Name {`), with its fields in order:
/// (name, element count: 1, or N of `name[N]`). Opaque handles (`typedef struct X X;`) are left out.
pub fn header_structs(header: &str) -> Result<Vec<(String, Fields)>, String> {
    let code = strip_comments(header);
    let mut out = Vec::new();
    let mut rest = code.as_str();
    while let Some(at) = rest.find("typedef struct ") {
        rest = &rest[at + "typedef struct ".len()..];
        let name_len = rest.bytes().take_while(|&b| is_ident(b)).count();
        let name = rest[..name_len].to_owned();
        let after = rest[name_len..].trim_start();
        if !after.starts_with('{') {
            continue; // opaque
        }
        let body_start = rest.len() - after.len() + 1;
        let body_len = rest[body_start..]
            .find('}')
            .ok_or_else(|| format!("{HEADER}: struct {name} has no closing brace"))?;
        let body = &rest[body_start..body_start + body_len];
        let mut fields = Vec::new();
        for decl in body.split(';').map(str::trim).filter(|d| !d.is_empty()) {
            let (decl, count) = match decl.split_once('[') {
                Some((d, n)) => {
                    let n = n.trim_end_matches(']').trim();
                    let n: u32 = n.parse().map_err(|_| {
                        format!("{HEADER}: struct {name}: array size `{n}` is not a number")
                    })?;
                    (d, n)
                }
                None => (decl, 1),
            };
            let field = ident_before(decl, decl.len())
                .ok_or_else(|| format!("{HEADER}: struct {name}: cannot read `{decl}`"))?;
            fields.push((field.to_owned(), count));
        }
        out.push((name, fields));
        rest = &rest[body_start + body_len..];
    }
    Ok(out)
}

/// The C functions the C# imports: each `[DllImport(...)]`'s `EntryPoint`, or, without one, the name of
/// the `extern` method it decorates.
pub fn csharp_imports(cs: &str) -> Result<BTreeSet<String>, String> {
    let code = strip_comments(cs);
    let mut out = BTreeSet::new();
    for chunk in code.split("[DllImport(").skip(1) {
        let attr_end = chunk
            .find(")]")
            .ok_or_else(|| format!("{NATIVE_CS}: a [DllImport( without its )]"))?;
        let attr = &chunk[..attr_end];
        let name = match attr.split_once("EntryPoint") {
            Some((_, e)) => e
                .split('"')
                .nth(1)
                .ok_or_else(|| format!("{NATIVE_CS}: EntryPoint without a string in `{attr}`"))?
                .to_owned(),
            None => {
                let decl = &chunk[attr_end..];
                let paren = decl
                    .find('(')
                    .ok_or_else(|| format!("{NATIVE_CS}: a [DllImport] on no method"))?;
                ident_before(decl, paren)
                    .ok_or_else(|| format!("{NATIVE_CS}: a [DllImport] on no method"))?
                    .to_owned()
            }
        };
        out.insert(name);
    }
    Ok(out)
}

/// The names of the structs the C# declares (`struct Name`).
fn csharp_structs(cs: &str) -> BTreeSet<String> {
    let code = strip_comments(cs);
    code.split("struct ")
        .skip(1)
        .map(|s| s.bytes().take_while(|&b| is_ident(b)).count())
        .zip(code.split("struct ").skip(1))
        .map(|(n, s)| s[..n].to_owned())
        .filter(|n| !n.is_empty())
        .collect()
}

/// What the C# lacks or has in excess, as problem lines (empty: in order).
pub fn compare(header: &str, native_cs: &str, interop_cs: &str) -> Result<Vec<String>, String> {
    let functions = header_functions(header);
    let imports = csharp_imports(native_cs)?;
    let mut problems = Vec::new();
    let missing: Vec<&str> = functions.difference(&imports).map(String::as_str).collect();
    if !missing.is_empty() {
        problems.push(format!(
            "{PACKAGE_DIR}/{NATIVE_CS} has no [DllImport] for {} of {HEADER}: {}",
            if missing.len() == 1 {
                "this function"
            } else {
                "these functions"
            },
            missing.join(", ")
        ));
    }
    let extra: Vec<&str> = imports.difference(&functions).map(String::as_str).collect();
    if !extra.is_empty() {
        problems.push(format!(
            "{PACKAGE_DIR}/{NATIVE_CS} imports what {HEADER} does not declare: {}",
            extra.join(", ")
        ));
    }
    let mirrors = csharp_structs(interop_cs);
    let unmirrored: Vec<String> = header_structs(header)?
        .into_iter()
        .map(|(n, _)| n)
        .filter(|n| !mirrors.contains(n))
        .collect();
    if !unmirrored.is_empty() {
        problems.push(format!(
            "{PACKAGE_DIR}/{INTEROP_DIR} has no C# struct mirroring {}",
            unmirrored.join(", ")
        ));
    }
    Ok(problems)
}

fn read(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// Every `.cs` file of `Runtime/Interop`, concatenated.
fn interop_sources(pkg: &Path) -> Result<String, String> {
    let dir = pkg.join(INTEROP_DIR);
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .map_err(|e| format!("cannot list {}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "cs"))
        .collect();
    names.sort();
    let mut all = String::new();
    for p in names {
        all.push_str(&read(&p)?);
        all.push('\n');
    }
    Ok(all)
}

/// `cargo xtask unity-check`'s binding check: fails naming every function of the header the C# does
/// not import (and every import the header lacks, and every struct without a mirror).
/// `pkg` is the package folder checked (the unpacked tarball, in `unity-check`).
pub fn check(root: &Path, pkg: &Path) -> Result<(), String> {
    let header = read(&root.join(HEADER))?;
    let native = read(&pkg.join(NATIVE_CS))?;
    let problems = compare(&header, &native, &interop_sources(pkg)?)?;
    if !problems.is_empty() {
        return Err(format!(
            "the C# bindings against the C header:\n  {}",
            problems.join("\n  ")
        ));
    }
    eprintln!(
        "xtask: C# bindings: all {} functions and {} structs of {HEADER} are bound",
        header_functions(&header).len(),
        header_structs(&header)?.len()
    );
    Ok(())
}

/// The C program that prints the header's struct layouts (`%u`: MinGW's C runtime lacks `%zu`), one
/// line each:
/// `struct NAME SIZE ELEMENTS` then per scalar element `field NAME INDEX OFFSET SIZE`.
fn layout_program(header: &str) -> Result<String, String> {
    let mut c = String::from(
        "#include <stddef.h>\n#include <stdio.h>\n#include \"abtf.h\"\n\nint main(void)\n{\n",
    );
    let mut index;
    for (name, fields) in header_structs(header)? {
        let elements: u32 = fields.iter().map(|(_, n)| n).sum();
        let _ = writeln!(
            c,
            "    printf(\"struct {name} %u {elements}\\n\", (unsigned)sizeof({name}));"
        );
        index = 0;
        for (field, count) in fields {
            for k in 0..count {
                let (member, elem) = if count == 1 {
                    (field.clone(), format!("(({name} *)0)->{field}"))
                } else {
                    (
                        format!("{field}[{k}]"),
                        format!("(({name} *)0)->{field}[0]"),
                    )
                };
                let _ = writeln!(
                    c,
                    "    printf(\"field {name} {index} %u %u\\n\", (unsigned)offsetof({name}, {member}), (unsigned)sizeof({elem}));"
                );
                index += 1;
            }
        }
    }
    c.push_str("    return 0;\n}\n");
    Ok(c)
}

/// Compiles and runs [`layout_program`] with the host C compiler (`$CC` or `cc`) and writes its output
/// to `<dir>/c_layout.txt`.
pub fn c_layout(root: &Path, dir: &Path) -> Result<(), String> {
    let header = read(&root.join(HEADER))?;
    let src = dir.join("c_layout.c");
    let exe = dir.join("c_layout");
    std::fs::write(&src, layout_program(&header)?)
        .map_err(|e| format!("writing {}: {e}", src.display()))?;
    let include = root.join(HEADER);
    let include = include.parent().unwrap_or(root);
    output(
        Command::new(std::env::var("CC").unwrap_or_else(|_| "cc".into()))
            .args(["-std=c11", "-Wall", "-Werror", "-I"])
            .arg(include)
            .arg(&src)
            .arg("-o")
            .arg(&exe),
    )?;
    let text = output(&mut Command::new(&exe))?;
    let path = dir.join("c_layout.txt");
    std::fs::write(&path, &text).map_err(|e| format!("writing {}: {e}", path.display()))?;
    eprintln!(
        "xtask: C layout of {} structs in {}",
        text.lines().filter(|l| l.starts_with("struct ")).count(),
        path.display()
    );
    Ok(())
}

/// The same layout program cross-compiled with MinGW-w64 and run under Wine: the Windows plugin's
/// structs must be laid out exactly as the Linux one's (`<dir>/c_layout.txt`), since one set of C#
/// mirrors serves both.
pub fn c_layout_windows(root: &Path, dir: &Path) -> Result<(), String> {
    let src = dir.join("c_layout.c");
    let exe = dir.join("c_layout.exe");
    let include = root.join(HEADER);
    let include = include.parent().unwrap_or(root);
    output(
        Command::new(super::wine::MINGW_GCC)
            .args(["-std=c11", "-Wall", "-Werror", "-static", "-I"])
            .arg(include)
            .arg(&src)
            .arg("-o")
            .arg(&exe),
    )?;
    // Its stdout only: Wine may talk on stderr (a prefix being created, say).
    let mut wine = super::wine::command(root, &exe, dir);
    let run = wine
        .output()
        .map_err(|e| format!("cannot start {wine:?}: {e}"))?;
    if !run.status.success() {
        return Err(format!(
            "{wine:?} failed ({}):\n{}{}",
            run.status,
            String::from_utf8_lossy(&run.stdout),
            String::from_utf8_lossy(&run.stderr)
        ));
    }
    let windows = String::from_utf8_lossy(&run.stdout).replace("\r\n", "\n");
    let linux = read(&dir.join("c_layout.txt"))?;
    if let Some((l, w)) = linux.lines().zip(windows.lines()).find(|(l, w)| l != w) {
        return Err(format!(
            "the structs of {HEADER} are laid out differently on Windows (MinGW-w64) than on Linux: \
             `{w}` vs `{l}`; one set of C# mirrors cannot serve both plugins"
        ));
    }
    if linux.lines().count() != windows.lines().count() {
        return Err(format!(
            "the layout program printed {} lines under Wine, {} on Linux:\n{windows}",
            windows.lines().count(),
            linux.lines().count()
        ));
    }
    eprintln!(
        "xtask: the {} structs of {HEADER} have the same layout on Windows (MinGW-w64, Wine) as on Linux",
        linux.lines().filter(|l| l.starts_with("struct ")).count()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> String {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        std::fs::read_to_string(root.join(HEADER)).unwrap()
    }

    fn native_cs() -> String {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        std::fs::read_to_string(root.join(PACKAGE_DIR).join(NATIVE_CS)).unwrap()
    }

    #[test]
    fn reads_every_function_of_the_header() {
        let f = header_functions(&header());
        for name in [
            "abtf_abi_version",
            "abtf_open",
            "abtf_close",
            "abtf_lookup_wide",
            "abtf_upload_begin_subset",
            "abtf_get_render_event_func",
            "abtf_plan",
            "abtf_keyword_name",
        ] {
            assert!(f.contains(name), "{name} not found in {f:?}");
        }
        // Comments and struct fields name functions too; they are not declarations.
        assert!(!f.contains("abtf_evaluate_star") && f.iter().all(|n| !n.contains('*')));
        assert!(f.len() >= 30, "{f:?}");
    }

    #[test]
    fn a_function_added_to_the_header_is_missing_from_the_csharp() {
        let h = header();
        let cs = native_cs();
        assert_eq!(
            compare(&h, &cs, "").unwrap().len(),
            1,
            "only the structs lack mirrors"
        );
        let grown = h.replace(
            "#ifdef __cplusplus\n}  // extern \"C\"",
            "// A new function, with a comment naming abtf_in_a_comment(void).\n\
             AbtfStatus abtf_new_thing(const struct AbtfMaterial *material,\n\
                                       uint32_t *out_value);\n\n\
             #ifdef __cplusplus\n}  // extern \"C\"",
        );
        assert_ne!(grown, h, "the insertion point moved");
        let f = header_functions(&grown);
        assert!(f.contains("abtf_new_thing") && !f.contains("abtf_in_a_comment"));
        let problems = compare(&grown, &cs, "").unwrap();
        assert!(
            problems[0].contains("no [DllImport] for this function")
                && problems[0].ends_with(": abtf_new_thing"),
            "{problems:?}"
        );
    }

    #[test]
    fn reads_imports_with_and_without_entry_points() {
        let cs = r#"
            [DllImport(DllName, EntryPoint = "abtf_a")]
            public static extern uint A();
            [DllImport("abtf")] public static extern void abtf_b(IntPtr p);
            // [DllImport(DllName, EntryPoint = "abtf_commented_out")]
            [DllImport(DllName, CallingConvention = CallingConvention.Cdecl, EntryPoint = "abtf_c")]
            static extern int C(int x);
        "#;
        let got: Vec<String> = csharp_imports(cs).unwrap().into_iter().collect();
        assert_eq!(got, ["abtf_a", "abtf_b", "abtf_c"]);
        let problems = compare(
            "uint32_t abtf_a(void);\nvoid abtf_b(void *p);\nint abtf_d(int);\n",
            cs,
            "",
        )
        .unwrap();
        assert_eq!(problems.len(), 2, "{problems:?}");
        assert!(problems[0].ends_with(": abtf_d") && problems[1].ends_with(": abtf_c"));
    }

    #[test]
    fn reads_struct_fields_and_arrays() {
        let s = header_structs(&header()).unwrap();
        let wide = &s.iter().find(|(n, _)| n == "AbtfLookupWide").unwrap().1;
        assert_eq!(
            wide.iter()
                .map(|(f, n)| format!("{f}{n}"))
                .collect::<Vec<_>>(),
            [
                "rows1",
                "cols1",
                "pole_row_mask1",
                "nodes16",
                "row_weights4",
                "col_weights4",
                "scale1"
            ]
        );
        let scene = &s.iter().find(|(n, _)| n == "AbtfScene").unwrap().1;
        assert_eq!(scene[0], ("lights".to_owned(), 1));
        assert_eq!(scene.last().unwrap(), &("surface_frame".to_owned(), 9));
        let desc = &s.iter().find(|(n, _)| n == "AbtfUploadDesc").unwrap().1;
        assert_eq!(desc[0].0, "textures");
        assert!(!s
            .iter()
            .any(|(n, _)| n == "AbtfMaterial" || n == "AbtfUpload"));
        let program = layout_program(&header()).unwrap();
        assert!(program.contains("offsetof(AbtfLookupWide, nodes[15])"));
    }

    #[test]
    fn strips_both_comment_kinds() {
        assert_eq!(strip_comments("a /* b */ c // d\ne"), "a   c \ne");
        assert_eq!(strip_comments("x /* unterminated"), "x  ");
    }
}
