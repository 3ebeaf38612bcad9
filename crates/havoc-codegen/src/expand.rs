//! From macro input or a model file to generated modules.

use std::path::{Path, PathBuf};

use proc_macro2::TokenStream;
use quote::quote;

use havoc_model::{Diagnostic, Loader};

use crate::conditioning::{conditioning, DEFAULT_RANGE_HZ};
use crate::emit::{generate_with, Generated, Precision};

/// What `model!` takes before the model, as `key = value,` pairs:
/// `precision = f32` (or `f64`, the default) and `frequencies = LO..HI` (Hz, the range the
/// f32 conditioning check covers; default the ISO 5349-1 bands, 5.6–1,400 Hz).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// The solver's arithmetic.
    pub precision: Precision,
    /// The frequencies (Hz) an f32 solver is checked over.
    pub frequencies_hz: (f64, f64),
}

impl Default for Options {
    fn default() -> Options {
        Options {
            precision: Precision::F64,
            frequencies_hz: DEFAULT_RANGE_HZ,
        }
    }
}

/// A number literal (float or integer) as f64.
fn literal_hz(e: &syn::Expr) -> Option<f64> {
    match e {
        syn::Expr::Lit(syn::ExprLit {
            lit: syn::Lit::Float(f),
            ..
        }) => f.base10_parse().ok(),
        syn::Expr::Lit(syn::ExprLit {
            lit: syn::Lit::Int(i),
            ..
        }) => i.base10_parse::<u64>().ok().map(|v| v as f64),
        _ => None,
    }
}

/// Splits the leading `key = value,` options off the macro's input.
pub fn parse_options(input: TokenStream) -> Result<(Options, TokenStream), syn::Error> {
    use proc_macro2::{Spacing, TokenTree};
    let tokens: Vec<TokenTree> = input.into_iter().collect();
    let mut options = Options::default();
    let mut i = 0;
    let mut seen: Vec<String> = Vec::new();
    while let (Some(TokenTree::Ident(key)), Some(TokenTree::Punct(eq))) =
        (tokens.get(i), tokens.get(i + 1))
    {
        if eq.as_char() != '=' || eq.spacing() != Spacing::Alone {
            break;
        }
        let end = tokens[i + 2..]
            .iter()
            .position(|t| matches!(t, TokenTree::Punct(p) if p.as_char() == ','))
            .map_or(tokens.len(), |p| i + 2 + p);
        let value: TokenStream = tokens[i + 2..end].iter().cloned().collect();
        let name = key.to_string();
        if seen.contains(&name) {
            return Err(syn::Error::new(
                key.span(),
                format!("`{name}` is given twice"),
            ));
        }
        match name.as_str() {
            "precision" => {
                options.precision = match value.to_string().as_str() {
                    "f64" => Precision::F64,
                    "f32" => Precision::F32,
                    other => {
                        return Err(syn::Error::new_spanned(
                            value.clone(),
                            format!("`precision` is `f64` or `f32`, not `{other}`"),
                        ))
                    }
                }
            }
            "frequencies" => {
                let bad = || {
                    syn::Error::new_spanned(
                        value.clone(),
                        "`frequencies` is a range of two numbers in Hz, `LO..HI` with 0 < LO < HI (e.g. `5.6..1400.0`)",
                    )
                };
                let range: syn::ExprRange = syn::parse2(value.clone()).map_err(|_| bad())?;
                let lo = range.start.as_deref().and_then(literal_hz).ok_or_else(bad)?;
                let hi = range.end.as_deref().and_then(literal_hz).ok_or_else(bad)?;
                if !(lo > 0.0 && hi > lo && hi.is_finite()) {
                    return Err(bad());
                }
                options.frequencies_hz = (lo, hi);
            }
            other => {
                return Err(syn::Error::new(
                    key.span(),
                    format!("unknown option `{other}`: `model!` takes `precision = f64|f32` and `frequencies = LO..HI` before the model"),
                ))
            }
        }
        seen.push(name);
        if end == tokens.len() {
            return Err(syn::Error::new(
                key.span(),
                "expected `,` and then the model (a file path or an inline model) after the options",
            ));
        }
        i = end + 1;
    }
    Ok((options, tokens[i..].iter().cloned().collect()))
}

/// `path` relative to `base` (both absolute), with `..` where needed.
fn relative(path: &Path, base: &Path) -> Option<PathBuf> {
    use std::path::Component;
    let p: Vec<Component> = path.components().collect();
    let b: Vec<Component> = base.components().collect();
    if p.first() != b.first() {
        return None;
    }
    let common = p.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let mut out = PathBuf::new();
    for _ in common..b.len() {
        out.push("..");
    }
    for c in &p[common..] {
        out.push(c.as_os_str());
    }
    Some(out)
}

/// `include_str!` of every file read, so that editing a model rebuilds its
/// users; paths relative to the using crate's manifest, so the code is portable.
fn tracked(loader: &Loader, manifest_dir: &Path) -> Vec<TokenStream> {
    let base = manifest_dir
        .canonicalize()
        .unwrap_or_else(|_| manifest_dir.to_path_buf());
    loader
        .files_read
        .iter()
        .map(|f| match relative(f, &base) {
            Some(rel) => {
                let rel = format!("/{}", rel.to_string_lossy().replace('\\', "/"));
                quote!(
                    const _: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), #rel));
                )
            }
            None => {
                let abs = f.to_string_lossy().to_string();
                quote!(
                    const _: &str = include_str!(#abs);
                )
            }
        })
        .collect()
}

/// Builds and generates every model declared in `file` (not those it imports).
fn generate_all(
    loader: &Loader,
    file: usize,
    manifest_dir: &Path,
    options: &Options,
) -> Result<(TokenStream, Vec<Generated>), Vec<Diagnostic>> {
    let names: Vec<String> = loader
        .models_in(file)
        .into_iter()
        .map(str::to_string)
        .collect();
    if names.is_empty() {
        let mut errs: Vec<Diagnostic> = loader.diagnostics.clone();
        errs.push(Diagnostic::unlocated(
            havoc_model::Code::File,
            "no model to compile",
        ));
        return Err(errs);
    }
    let mut built = Vec::new();
    let mut errors = Vec::new();
    for name in &names {
        match loader.build(name) {
            Ok(m) => built.push(m),
            Err(e) => {
                for d in e {
                    // The same syntax error comes back from every model of a file: once is enough.
                    if !errors.iter().any(|x: &Diagnostic| {
                        x.code == d.code
                            && x.message == d.message
                            && x.span.map(|s| s.start()) == d.span.map(|s| s.start())
                    }) {
                        errors.push(d);
                    }
                }
            }
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let tracked = tracked(loader, manifest_dir);
    let mut out = TokenStream::new();
    let mut info = Vec::new();
    for m in &built {
        let eqs = havoc_model::derive(m);
        let mut g = generate_with(m, &eqs, &tracked, options.precision);
        // The model's own warnings, at their places where the spans are the compiler's (an
        // inline model); the message names the place in any case.
        let mut warnings = havoc_model::warnings::structural(m, &eqs);
        warnings.extend(static_instability(m, &eqs));
        for w in warnings {
            let at = loader
                .sources
                .location(&w)
                .map_or_else(String::new, |l| format!(" (at {l})"));
            let text = format!("havoc[{}]: {}{at}", w.code, w.message);
            let span = w
                .span
                .map_or_else(proc_macro2::Span::call_site, |s| s.joined());
            out.extend(compile_warning(&text, span));
            g.warnings.push(text);
        }
        if options.precision == Precision::F32 {
            let range = options.frequencies_hz;
            if let Some(w) = conditioning(m, &eqs, range).f32_warning(&m.name, range) {
                let text = format!("havoc[{}]: {w}", havoc_model::Code::IllConditioned);
                out.extend(compile_warning(&text, proc_macro2::Span::call_site()));
                g.warnings.push(text);
            }
        }
        out.extend(g.tokens.clone());
        info.push(g);
    }
    Ok((out, info))
}

/// W0201 where the stiffness matrix at the defaults has a clearly negative eigenvalue (below
/// −1e-9 of the largest in magnitude): the check `model!` can make without the eigenvalues of
/// the whole system, which the `havoc` crate computes for the CLI.
fn static_instability(
    model: &havoc_model::Model,
    eqs: &havoc_model::Equations,
) -> Option<Diagnostic> {
    let n = eqs.n();
    let num = eqs.evaluate(&model.defaults());
    let k = nalgebra::DMatrix::from_row_slice(n, n, &num.k.to_dense());
    if nalgebra::Cholesky::new(k.clone()).is_some() {
        return None;
    }
    let eigen = nalgebra::SymmetricEigen::new(k).eigenvalues;
    let scale = eigen.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let lowest = eigen.iter().copied().fold(f64::INFINITY, f64::min);
    (scale.is_finite() && lowest < -1e-9 * scale)
        .then(|| havoc_model::warnings::statically_unstable(model, lowest, scale))
}

/// A warning at compile time: stable Rust has no warning API for proc macros, so the use of
/// a deprecated constant carries the message (rustc prints it as `use of deprecated
/// constant ...: <message>` at the macro call).
fn compile_warning(message: &str, span: proc_macro2::Span) -> TokenStream {
    let used = proc_macro2::Ident::new("havoc_model_warning", span);
    quote! {
        const _: () = {
            #[deprecated(note = #message)]
            #[allow(non_upper_case_globals)]
            const havoc_model_warning: () = ();
            #used
        };
    }
}

/// Generates the modules of a model file (for `cargo xtask codegen`); paths
/// in `include_str!` are relative to `manifest_dir`. Errors come rendered.
pub fn expand_file(
    path: &Path,
    manifest_dir: &Path,
) -> Result<(TokenStream, Vec<Generated>), String> {
    expand_file_with(path, manifest_dir, &Options::default())
}

/// [`expand_file`] with options (precision, the f32 check's frequencies); an f32
/// module's conditioning warning is in its [`Generated::warnings`] too.
pub fn expand_file_with(
    path: &Path,
    manifest_dir: &Path,
    options: &Options,
) -> Result<(TokenStream, Vec<Generated>), String> {
    let mut loader = Loader::new();
    let Some(file) = loader.load_file(path) else {
        return Err(loader.sources.render_all(&loader.diagnostics));
    };
    generate_all(&loader, file, manifest_dir, options).map_err(|e| loader.sources.render_all(&e))
}

/// The whole `model!` macro: a string literal names a model file (relative to
/// the using crate's `CARGO_MANIFEST_DIR`); anything else is an inline model.
pub fn expand(input: TokenStream) -> TokenStream {
    let (options, input) = match parse_options(input) {
        Ok(split) => split,
        Err(e) => return e.to_compile_error(),
    };
    let manifest_dir =
        PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into()));
    if let Ok(lit) = syn::parse2::<syn::LitStr>(input.clone()) {
        let path = manifest_dir.join(lit.value());
        // Named as written: the absolute path depends on where the crate is built from.
        if let Err(e) = std::fs::metadata(&path) {
            return syn::Error::new(
                lit.span(),
                format!(
                    "cannot read model file `{}` (a path relative to the crate's directory, CARGO_MANIFEST_DIR): {e}",
                    lit.value()
                ),
            )
            .to_compile_error();
        }
        // Read the file with proc-macro2's own lexer, so its spans keep file
        // line:col for the diagnostics; switch back before emitting code.
        proc_macro2::fallback::force();
        let mut loader = Loader::new();
        let result = match loader.load_file(&path) {
            Some(file) => generate_all(&loader, file, &manifest_dir, &options)
                .map(|(_, info)| info.len())
                .map_err(|e| loader.sources.render_all(&e)),
            None => Err(loader.sources.render_all(&loader.diagnostics)),
        };
        proc_macro2::fallback::unforce();
        return match result {
            Ok(_) => {
                // Generate again with compiler spans (the forced pass only checked).
                let mut loader = Loader::new();
                match loader.load_file(&path) {
                    Some(file) => match generate_all(&loader, file, &manifest_dir, &options) {
                        Ok((tokens, _)) => tokens,
                        Err(e) => {
                            syn::Error::new(lit.span(), render_unlocated(&e)).to_compile_error()
                        }
                    },
                    None => syn::Error::new(lit.span(), format!("cannot read {}", path.display()))
                        .to_compile_error(),
                }
            }
            Err(text) => syn::Error::new(lit.span(), format!("model file has errors:\n{text}"))
                .to_compile_error(),
        };
    }
    let mut loader = Loader::new();
    let file = loader.load_tokens("model!", input, Some(&manifest_dir));
    match generate_all(&loader, file, &manifest_dir, &options) {
        Ok((tokens, _)) => tokens,
        Err(errors) => {
            let mut all: Option<syn::Error> = None;
            for d in &errors {
                let mut msg = format!("havoc[{}]: {}", d.code, d.message);
                if let Some(h) = &d.help {
                    msg.push_str(&format!("\nhelp: {h}"));
                }
                let span = d
                    .span
                    .map_or_else(proc_macro2::Span::call_site, |s| s.joined());
                let e = syn::Error::new(span, msg);
                match &mut all {
                    Some(a) => a.combine(e),
                    None => all = Some(e),
                }
            }
            all.map_or_else(TokenStream::new, |e| e.to_compile_error())
        }
    }
}

/// [`expand`] for a macro re-exported by another crate: `input` starts with
/// a bracketed path to `havoc_core` (e.g. `[$crate::__private::havoc_core]`),
/// which replaces every `::havoc_core` of the generated code, so the using
/// crate needs no dependency of its own on havoc-core.
pub fn expand_with_core(input: TokenStream) -> TokenStream {
    use proc_macro2::{Delimiter, TokenTree};
    let mut tokens = input.into_iter();
    match tokens.next() {
        Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Bracket => {
            let rest: TokenStream = tokens.collect();
            rebase_core(expand(rest), &g.stream())
        }
        _ => syn::Error::new(
            proc_macro2::Span::call_site(),
            "expected `[PATH_TO_HAVOC_CORE]` before the model",
        )
        .to_compile_error(),
    }
}

const KEYWORDS: [&str; 32] = [
    "as", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern", "fn", "for",
    "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return",
    "static", "struct", "trait", "type", "unsafe", "use", "where", "while", "yield",
];

/// `tokens` with each path rooted at `::havoc_core` rooted at `core` instead.
pub fn rebase_core(tokens: TokenStream, core: &TokenStream) -> TokenStream {
    use proc_macro2::{Group, TokenTree};
    let tokens: Vec<TokenTree> = tokens.into_iter().collect();
    let mut out = Vec::with_capacity(tokens.len());
    let mut i = 0;
    while i < tokens.len() {
        let is_colon = |t: &TokenTree| matches!(t, TokenTree::Punct(p) if p.as_char() == ':');
        // `a::havoc_core` continues a path; after a keyword (`use`, `impl`,
        // `if`, `as`, …) or punctuation, `::havoc_core` starts one.
        let follows_path = i > 0
            && matches!(&tokens[i - 1], TokenTree::Ident(id) if !KEYWORDS.contains(&id.to_string().as_str()));
        if !follows_path
            && i + 2 < tokens.len()
            && is_colon(&tokens[i])
            && is_colon(&tokens[i + 1])
            && matches!(&tokens[i + 2], TokenTree::Ident(id) if id == "havoc_core")
        {
            out.extend(core.clone());
            i += 3;
            continue;
        }
        out.push(match &tokens[i] {
            TokenTree::Group(g) => {
                let mut inner = Group::new(g.delimiter(), rebase_core(g.stream(), core));
                inner.set_span(g.span());
                TokenTree::Group(inner)
            }
            t => t.clone(),
        });
        i += 1;
    }
    out.into_iter().collect()
}

fn render_unlocated(errors: &[Diagnostic]) -> String {
    errors
        .iter()
        .map(|d| d.message.clone())
        .collect::<Vec<_>>()
        .join("\n")
}

/// Formats generated tokens as a readable Rust file with a header.
pub fn format_file(tokens: &TokenStream, header: &str) -> Result<String, String> {
    let file: syn::File =
        syn::parse2(tokens.clone()).map_err(|e| format!("generated code does not parse: {e}"))?;
    let body = prettyplease::unparse(&file);
    let mut out = String::new();
    for line in header.lines() {
        out.push_str("// ");
        out.push_str(line);
        out.push('\n');
    }
    out.push('\n');
    out.push_str(&body);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every root `::havoc_core` path, also after keywords (`use`, `impl`,
    /// `if`, `as`) and inside groups, moves to the given root; a path that
    /// merely continues through a segment named `havoc_core` does not.
    #[test]
    fn core_paths_are_rebased() {
        let code = quote! {
            use ::havoc_core::Complex64;
            impl ::havoc_core::FrequencyResponse for X {}
            fn f() { if ::havoc_core::lanes::all_lanes(s, ok) { let _ = <S as ::havoc_core::lanes::Simd>::F64_LANES; } }
            const _: () = other::havoc_core::x;
        };
        let core = quote!(krate::__private::havoc_core);
        let out = rebase_core(code, &core).to_string();
        assert_eq!(out.matches(":: havoc_core").count(), 5, "{out}");
        assert_eq!(out.matches("__private :: havoc_core").count(), 4, "{out}");
        assert!(out.contains("other :: havoc_core :: x"), "{out}");
        assert!(!out.contains("use :: havoc_core"), "{out}");
    }

    /// The bundled models' generated code keeps no path to `::havoc_core`
    /// once rebased.
    #[test]
    fn generated_code_refers_to_the_given_root_only() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let (tokens, _) =
            expand_file(&root.join("models/hand8_isolator_dva.havoc"), &root).unwrap();
        let before = tokens.to_string();
        assert!(before.matches(":: havoc_core").count() > 50);
        let after = rebase_core(tokens, &quote!(krate::core_reexport)).to_string();
        assert!(!after.contains("havoc_core"), "a path was left");
        assert_eq!(
            after.matches("krate :: core_reexport").count(),
            before.matches(":: havoc_core").count()
        );
    }
}
