#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| safeplan_fuzz::planner_entry(data));
