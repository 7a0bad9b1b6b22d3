//! Structure-aware: a shipped design from cases/ with 1–4 JSON-level mutations (values replaced
//! by extremes, keys deleted or added, elements duplicated), so inputs get past the parser and
//! exercise validation, actuator expansion, meshing, assembly and (small meshes) the solver.
#![no_main]
use arbitrary::Unstructured;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let Ok(which) = u.choose_index(flapmodal_fuzz::SHIPPED_DESIGNS.len()) else {
        return;
    };
    let mut v: serde_json::Value =
        serde_json::from_str(flapmodal_fuzz::SHIPPED_DESIGNS[which]).expect("shipped design");
    if flapmodal_fuzz::mutate(&mut v, &mut u).is_err() {
        return;
    }
    let text = serde_json::to_string(&v).expect("serialise");
    flapmodal_fuzz::check_design_text(&text, 40);
});
