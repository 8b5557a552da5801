#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| safeplan_fuzz::model_builder(data));
