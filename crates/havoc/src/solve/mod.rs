//! The interpreter back end: the scalar solver that walks the elimination plan per
//! frequency ([`solver`]), its batched walk over SIMD lanes of frequencies and the
//! sensitivities' solves on the same walk (private), the
//! frequency grids, response tables and band RMS values built on them ([`sweep`]), and the
//! choice of back end for analyses that solve at many parameter sets ([`family`]).

pub(crate) mod batched;
pub(crate) mod derived;
pub mod family;
pub(crate) mod program;
pub(crate) mod projection;
pub mod solver;
pub mod sweep;

/// A chain of `n` masses for the unit tests: each linked to the next, the first to the input,
/// its one output at the far end; link i's stiffness is the parameter `k{i}`, so that
/// parameter sets differ.
#[cfg(test)]
pub(crate) fn test_chain(n: usize) -> havoc_model::Model {
    let mut text = String::from("model chain {\n    input base: x;\n");
    for i in 0..n {
        let parent = if i == 0 {
            "base".into()
        } else {
            format!("m{}", i - 1)
        };
        text.push_str(&format!(
            "    param k{i}: stiffness = 2e4 N/m;\n    mass m{i} = 0.5 kg;\n    link l{i}: {parent} -- m{i} {{ k = k{i}, c = 15 N*s/m }}\n"
        ));
    }
    text.push_str(&format!("    output T = m{} / base;\n}}\n", n - 1));
    let mut loader = havoc_model::Loader::new();
    loader.load_str("chain.havoc", &text, None);
    loader.build("chain").expect("the chain builds")
}
