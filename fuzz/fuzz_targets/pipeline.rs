//! Fuzzes parse + check + derive + evaluate + solve on arbitrary text.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = havoc::pipeline::run_text(text, None);
    }
    // Spans are kept per thread; drop them so memory stays bounded over millions of inputs.
    proc_macro2::extra::invalidate_current_thread_spans();
});
