#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Some(problem) = vkshade::tools::fuzzing::obj(data) {
        panic!("{problem}");
    }
});
