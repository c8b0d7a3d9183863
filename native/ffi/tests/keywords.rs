//! One keyword vocabulary: the C# constants the Unity package uses are generated from
//! native/src/keyword.rs (`cargo xtask keywords` or `ABTF_BLESS=1 cargo test -p abtf-ffi --test keywords`
//! rewrites them), the C ABI names the same keywords, and
//! every HLSL source tests only names from the list.

use abtf_core::keyword::{self, ALL};
use std::ffi::CStr;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    // native/ffi → the repository root.
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .to_path_buf()
}

#[test]
fn the_checked_in_csharp_keywords_match_the_list() {
    let path = root().join("unity-package/Runtime/Core/AbtfKeywords.cs");
    if std::env::var_os("ABTF_BLESS").is_some_and(|v| v == "1") {
        std::fs::write(&path, keyword::csharp_source()).unwrap();
        return;
    }
    let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        checked_in == keyword::csharp_source(),
        "{} is stale: run `cargo xtask keywords`",
        path.display()
    );
}

/// The C header's `AbtfKeyword` values are the list's plan bits (the enum is what cbindgen writes; the
/// list is the one definition).
#[test]
fn the_c_enum_is_the_lists_plan_bits() {
    use abtf::ffi::AbtfKeyword as K;
    let enum_values = [
        (K::Nearest, "ABTF_NEAREST"),
        (K::Bilinear, "ABTF_BILINEAR"),
        (K::CatmullRom, "ABTF_CATMULL_ROM"),
        (K::Isotropic, "ABTF_ISOTROPIC"),
        (K::ObserverFalloff, "ABTF_OBSERVER_FALLOFF"),
        (K::AdditionalLights, "ABTF_ADDITIONAL_LIGHTS"),
        (K::LayerRemap, "ABTF_LAYER_REMAP"),
    ];
    for (k, name) in enum_values {
        let listed = keyword::of_plan_bit(k as u32)
            .unwrap_or_else(|| panic!("{name}: no plan bit {}", k as u32));
        assert_eq!(listed.name, name);
    }
    let with_bits = ALL.iter().filter(|k| k.plan_bit != 0).count();
    assert_eq!(
        with_bits,
        enum_values.len(),
        "a plan keyword of the list has no AbtfKeyword value"
    );
}

#[test]
fn the_c_abi_names_every_plan_keyword_from_the_list() {
    for k in ALL.iter().filter(|k| k.plan_bit != 0) {
        let p = abtf::ffi::abtf_keyword_name(k.plan_bit);
        assert!(!p.is_null(), "{}", k.name);
        // SAFETY: a non-NULL result is a static NUL-terminated string.
        let name = unsafe { CStr::from_ptr(p) };
        assert_eq!(name, k.c_name);
    }
    assert!(abtf::ffi::abtf_keyword_name(128).is_null());
}

/// Every `ABTF_…` identifier an HLSL or ShaderLab source tests with `defined(…)`, declares as a
/// keyword on a `#pragma multi_compile*` / `shader_feature*` / `dynamic_branch*` line, or shows with
/// `[Toggle(…)]`.
fn keywords_used(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for pat in ["defined(", "[Toggle("] {
        let mut rest = text;
        while let Some(i) = rest.find(pat) {
            rest = &rest[i + pat.len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if name.contains("ABTF_") {
                out.push(name);
            }
        }
    }
    for line in text.lines() {
        let mut w = line.split_whitespace();
        if w.next() != Some("#pragma") {
            continue;
        }
        let directive = w.next().unwrap_or("");
        if ["multi_compile", "shader_feature", "dynamic_branch"]
            .iter()
            .any(|d| directive.starts_with(d))
        {
            out.extend(w.filter(|k| k.starts_with("ABTF_")).map(str::to_owned));
        }
    }
    out
}

#[test]
fn pragma_lines_count_as_keyword_declarations() {
    let used = keywords_used(
        "#pragma multi_compile_local_fragment _ ABTF_TILING_WANG ABTF_MADE_UP\n\
         #pragma dynamic_branch_local_fragment _ ABTF_ISOTROPIC\n#pragma vertex vert\n",
    );
    assert_eq!(used, ["ABTF_TILING_WANG", "ABTF_MADE_UP", "ABTF_ISOTROPIC"]);
}

#[test]
fn every_shader_spells_keywords_from_the_list() {
    // Include guards, and the accessor macros an includer defines (not keywords: abtf.hlsl reads
    // angles, the remap table and PCA tables through them).
    let not_keywords = |n: &str| {
        n.ends_with("_INCLUDED")
            || matches!(
                n,
                "ABTF_THETA"
                    | "ABTF_PHI"
                    | "ABTF_REMAP"
                    | "ABTF_PCA_TABLE"
                    // a pass's switch (abtf_switches.hlsl), not a keyword
                    | "ABTF_DYNAMIC_BRANCHES"
            )
    };
    let mut files = Vec::new();
    for dir in [
        "shaders",
        "unity-package/ShaderLibrary",
        "unity-package/Shaders",
    ] {
        for e in std::fs::read_dir(root().join(dir)).unwrap() {
            let p = e.unwrap().path();
            if matches!(
                p.extension().and_then(|x| x.to_str()),
                Some("hlsl" | "shader")
            ) {
                files.push(p);
            }
        }
    }
    assert!(files.len() >= 5, "{files:?}");
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        for name in keywords_used(&text) {
            assert!(
                not_keywords(&name) || ALL.iter().any(|k| k.name == name),
                "{} tests `{name}`, which is not in native/src/keyword.rs",
                f.display()
            );
        }
    }
}
